#include "hal/can/candump_line.hpp"

#include <gtest/gtest.h>

#include <string>

namespace {

using arkin::hal::CanFrame;

std::string line_of(const CanFrame& f, std::int64_t t) {
  char buf[arkin::hal::kCandumpLineMax];
  const std::size_t n = arkin::hal::format_candump_line(f, t, "vcan0", buf, sizeof(buf));
  return std::string(buf, n);
}

TEST(CandumpLine, FormatsLikeCandumpMinusL) {
  const CanFrame f = arkin::hal::make_frame(0x181, {0x37, 0x02, 0xE8, 0x03, 0x00, 0x00});
  EXPECT_EQ(line_of(f, 1'700'000'000'123'456'789), "(1700000000.123456) vcan0 181#3702E8030000\n");
  CanFrame sync = arkin::hal::make_frame(0x80, {});
  EXPECT_EQ(line_of(sync, 5'000'000), "(0000000000.005000) vcan0 080#\n");
  CanFrame ext = arkin::hal::make_frame(0x1ABCDE, {0xFF});
  ext.flags = CanFrame::kExtended;
  EXPECT_EQ(line_of(ext, 0), "(0000000000.000000) vcan0 001ABCDE#FF\n");
  CanFrame err = arkin::hal::make_frame(0x40, {0, 0, 0, 0, 0, 0, 0, 0});
  err.flags = CanFrame::kError;
  EXPECT_EQ(line_of(err, 0), "(0000000000.000000) vcan0 20000040#0000000000000000\n");
}

TEST(CandumpLine, ParsesWhatItFormatsIncludingFd) {
  CanFrame fd;
  fd.id = 0x123;
  fd.flags = CanFrame::kFd | CanFrame::kBitRateSwitch;
  fd.len = 12;
  for (int i = 0; i < 12; ++i) fd.data[static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(i * 17);
  const std::string text = line_of(fd, 42'000'001'000);
  CanFrame back;
  std::int64_t t = 0;
  std::string_view iface;
  ASSERT_TRUE(arkin::hal::parse_candump_line(text, back, &t, &iface));
  EXPECT_EQ(t, 42'000'001'000);
  EXPECT_EQ(iface, "vcan0");
  EXPECT_EQ(back.id, 0x123u);
  EXPECT_EQ(back.flags, fd.flags);
  ASSERT_EQ(back.len, 12);
  EXPECT_EQ(back.data[11], 11 * 17);
}

TEST(CandumpLine, RejectsMalformedLines) {
  CanFrame f;
  EXPECT_FALSE(arkin::hal::parse_candump_line("", f));
  EXPECT_FALSE(arkin::hal::parse_candump_line("(1.0) vcan0 18#00", f));                   // 2-digit id
  EXPECT_FALSE(arkin::hal::parse_candump_line("(1.0) vcan0 181#001122334455667788", f));  // 9 bytes classic
  EXPECT_FALSE(arkin::hal::parse_candump_line("(x) vcan0 181#00", f));
  EXPECT_TRUE(arkin::hal::parse_candump_line("(1.5) can0 7FF#R", f));
  EXPECT_TRUE(f.flags & CanFrame::kRemote);
}

}  // namespace
