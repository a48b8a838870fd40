#include "core/status.h"

#include <gtest/gtest.h>

#include "core/options.h"

namespace vrg {
namespace {

TEST(StatusTest, DefaultIsOk) {
  Status s;
  EXPECT_TRUE(s.ok());
  EXPECT_EQ(s.ToString(), "ok");
}

TEST(StatusTest, MessagesNameFileAndFieldOrOffset) {
  const Status field = Status::AtField(StatusCode::kInvalidArgument, "a.glb", "category", "bad");
  EXPECT_EQ(field.message(), "a.glb: field 'category': bad");
  const Status offset = Status::AtOffset(StatusCode::kDataLoss, "b.vrgrec", 4096, "checksum");
  EXPECT_EQ(offset.message(), "b.vrgrec: byte 4096: checksum");
  EXPECT_EQ(offset.code(), StatusCode::kDataLoss);
  EXPECT_EQ(offset.WithContext("import").message(), "import: b.vrgrec: byte 4096: checksum");
}

StatusOr<int> Half(int x) {
  if (x % 2) return Status::InvalidArgument("odd");
  return x / 2;
}

Status UseHalf(int x, int* out) {
  VRG_ASSIGN_OR_RETURN(*out, Half(x));
  VRG_RETURN_IF_ERROR(CheckOptionRange("Opts.value", *out, 0, 10));
  return Status::Ok();
}

TEST(StatusTest, StatusOrAndMacrosPropagate) {
  int out = -1;
  EXPECT_TRUE(UseHalf(8, &out).ok());
  EXPECT_EQ(out, 4);
  EXPECT_EQ(UseHalf(7, &out).message(), "odd");
  EXPECT_EQ(UseHalf(40, &out).message(), "Opts.value: must be in [0, 10], got 20");
}

TEST(StatusTest, StatusOrFromOkStatusIsAnError) {
  StatusOr<int> s{Status::Ok()};
  EXPECT_FALSE(s.ok());
}

}  // namespace
}  // namespace vrg
