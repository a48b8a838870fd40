#include "image/png.h"

#include <png.h>

#include <cstdio>
#include <filesystem>

namespace vrg {

Status WritePngRgb(const std::string& path, int width, int height,
                   const std::vector<uint8_t>& rgb) {
  if (rgb.size() != static_cast<size_t>(width) * height * 3)
    return Status::InvalidArgument(path + ": image buffer size does not match " +
                                   std::to_string(width) + "x" + std::to_string(height));
  return WritePng(path, width, height, 3, rgb.data());
}

namespace {

// Writes rows of `bit_depth` 8 or 16 (16-bit samples given in host order, written big-endian).
Status WritePngRows(const std::string& path, int width, int height, int channels, int bit_depth,
                    const uint8_t* pixels) {
  std::error_code ec;
  const std::filesystem::path target(path);
  if (target.has_parent_path()) std::filesystem::create_directories(target.parent_path(), ec);
  const std::string tmp = path + ".tmp";
  FILE* fp = std::fopen(tmp.c_str(), "wb");
  if (!fp) return Status::IoError(path + ": cannot create");
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!png || !info || setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    std::fclose(fp);
    std::remove(tmp.c_str());
    return Status::IoError(path + ": PNG encoding failed");
  }
  png_init_io(png, fp);
  png_set_IHDR(png, info, width, height, bit_depth,
               channels == 3 ? PNG_COLOR_TYPE_RGB : PNG_COLOR_TYPE_GRAY, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  const uint16_t probe = 1;
  if (bit_depth == 16 && *reinterpret_cast<const uint8_t*>(&probe) == 1) png_set_swap(png);
  const size_t row_bytes = static_cast<size_t>(width) * channels * (bit_depth / 8);
  for (int y = 0; y < height; ++y) {
    png_write_row(png, const_cast<png_bytep>(&pixels[static_cast<size_t>(y) * row_bytes]));
  }
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  if (std::fclose(fp) != 0 || std::rename(tmp.c_str(), path.c_str()) != 0) {
    return Status::IoError(path + ": write failed");
  }
  return Status::Ok();
}

}  // namespace

Status WritePng(const std::string& path, int width, int height, int channels,
                const uint8_t* pixels) {
  if (channels != 1 && channels != 3)
    return Status::InvalidArgument(path + ": PNG with " + std::to_string(channels) + " channels");
  return WritePngRows(path, width, height, channels, 8, pixels);
}

Status WritePngGrey16(const std::string& path, int width, int height, const uint16_t* pixels) {
  return WritePngRows(path, width, height, 1, 16, reinterpret_cast<const uint8_t*>(pixels));
}

}  // namespace vrg
