#include "render/image_files.h"

#include <ImathBox.h>
#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <ImfMatrixAttribute.h>
#include <ImfOutputFile.h>
#include <ImfStringAttribute.h>
#include <half.h>

#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>

#include "image/png.h"

namespace vrg {
namespace {

Imath::M44f M44(const Rigid3d& t) {
  double r[9];
  RotationToMatrix(t.rotation, r);
  // Imath matrices multiply row vectors (p' = p * M): store the transpose of the column form.
  return Imath::M44f(static_cast<float>(r[0]), static_cast<float>(r[3]), static_cast<float>(r[6]),
                     0, static_cast<float>(r[1]), static_cast<float>(r[4]),
                     static_cast<float>(r[7]), 0, static_cast<float>(r[2]),
                     static_cast<float>(r[5]), static_cast<float>(r[8]), 0,
                     static_cast<float>(t.translation.x), static_cast<float>(t.translation.y),
                     static_cast<float>(t.translation.z), 1);
}

Status Prepare(const std::string& path) {
  std::error_code ec;
  const std::filesystem::path p(path);
  if (p.has_parent_path()) std::filesystem::create_directories(p.parent_path(), ec);
  if (ec) return Status::IoError(path + ": cannot create directory: " + ec.message());
  return Status::Ok();
}

Status Commit(const std::string& tmp, const std::string& path) {
  if (std::rename(tmp.c_str(), path.c_str()) != 0) return Status::IoError(path + ": rename failed");
  return Status::Ok();
}

}  // namespace

Status WriteDepthExr(const std::string& path, const ViewImages& v, const Camera& c) {
  VRG_RETURN_IF_ERROR(Prepare(path));
  const std::string tmp = path + ".tmp";
  try {
    Imf::Header h(v.width, v.height);
    h.compression() = Imf::ZIP_COMPRESSION;
    h.channels().insert(kDepthChannel, Imf::Channel(Imf::FLOAT));
    h.insert("depth_convention",
             Imf::StringAttribute("z along the optical axis, metres, 0 = no hit"));
    h.insert("camera_convention",
             Imf::StringAttribute("opencv: x right, y down, z forward, pixel centres at integers"));
    h.insert("K", Imf::M33fAttribute(
                      Imath::M33f(static_cast<float>(c.fx), 0, static_cast<float>(c.cx), 0,
                                  static_cast<float>(c.fy), static_cast<float>(c.cy), 0, 0, 1)));
    h.insert("cam_from_world", Imf::M44fAttribute(M44(c.cam_from_world)));
    Imf::FrameBuffer fb;
    fb.insert(kDepthChannel,
              Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(const_cast<float*>(v.depth.data())),
                         sizeof(float), sizeof(float) * v.width));
    Imf::OutputFile out(tmp.c_str(), h);
    out.setFrameBuffer(fb);
    out.writePixels(v.height);
  } catch (const std::exception& e) {
    std::remove(tmp.c_str());
    return Status::IoError(path + ": OpenEXR: " + e.what());
  }
  return Commit(tmp, path);
}

Status WriteNocsExr(const std::string& path, const ViewImages& v) {
  VRG_RETURN_IF_ERROR(Prepare(path));
  const std::string tmp = path + ".tmp";
  try {
    const size_t n = static_cast<size_t>(v.width) * v.height;
    std::vector<half> rgb(3 * n);
    if (!v.nocs_half.empty()) {
      for (size_t i = 0; i < 3 * n; ++i) rgb[i].setBits(v.nocs_half[i]);
    } else {
      for (size_t i = 0; i < 3 * n; ++i) rgb[i] = half(v.nocs[i]);
    }
    Imf::Header h(v.width, v.height);
    h.compression() = Imf::ZIP_COMPRESSION;  // lossless (never DWA/B44 for labels)
    for (const char* ch : {"R", "G", "B"}) h.channels().insert(ch, Imf::Channel(Imf::HALF));
    h.insert("content",
             Imf::StringAttribute("NOCS x, y, z in [0, 1] as R, G, B; NaN off the garment"));
    Imf::FrameBuffer fb;
    const char* names[3] = {"R", "G", "B"};
    for (int k = 0; k < 3; ++k) {
      fb.insert(names[k], Imf::Slice(Imf::HALF, reinterpret_cast<char*>(rgb.data() + k),
                                     3 * sizeof(half), 3 * sizeof(half) * v.width));
    }
    Imf::OutputFile out(tmp.c_str(), h);
    out.setFrameBuffer(fb);
    out.writePixels(v.height);
  } catch (const std::exception& e) {
    std::remove(tmp.c_str());
    return Status::IoError(path + ": OpenEXR: " + e.what());
  }
  return Commit(tmp, path);
}

StatusOr<std::vector<float>> ReadDepthExr(const std::string& path, int* width, int* height) {
  try {
    Imf::InputFile in(path.c_str());
    const Imath::Box2i dw = in.header().dataWindow();
    *width = dw.max.x - dw.min.x + 1;
    *height = dw.max.y - dw.min.y + 1;
    // A lone "Z" channel (other tools' depth files) is read too.
    const char* channel = in.header().channels().findChannel(kDepthChannel) ? kDepthChannel : "Z";
    if (!in.header().channels().findChannel(channel))
      return Status::DataLoss(path + ": no depth channel ('" + std::string(kDepthChannel) + "')");
    std::vector<float> z(static_cast<size_t>(*width) * *height);
    Imf::FrameBuffer fb;
    fb.insert(channel, Imf::Slice(Imf::FLOAT,
                                  reinterpret_cast<char*>(z.data() - dw.min.x - dw.min.y * *width),
                                  sizeof(float), sizeof(float) * *width));
    in.setFrameBuffer(fb);
    in.readPixels(dw.min.y, dw.max.y);
    return z;
  } catch (const std::exception& e) {
    return Status::DataLoss(path + ": OpenEXR: " + e.what());
  }
}

Status WriteDepthPng(const std::string& path, const ViewImages& v) {
  std::vector<uint16_t> mm(v.depth.size());
  for (size_t i = 0; i < mm.size(); ++i) {
    const double d = std::round(v.depth[i] * 1000.0);
    mm[i] = d >= 1 && d <= 65535 ? static_cast<uint16_t>(d) : 0;
  }
  return WritePngGrey16(path, v.width, v.height, mm.data());
}

Status WriteMaskPng(const std::string& path, const ViewImages& v) {
  return WritePng(path, v.width, v.height, 1, v.mask.data());
}

}  // namespace vrg
