// The drive's EDS: generated from its object dictionary, committed as hal/virtual_arm/arkin-arm.eds (and
// kept equal to what the program writes), read back by the EDS reader, and checked against what the drive
// answers over SDO on the loopback bus in both directions, for every personality. The reader on
// hand-written and broken files.
#include "hal/canopen/eds.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>

#include "drive_rig.hpp"
#include "hal/virtual_arm/drive_eds.hpp"

namespace {

using namespace arkin::hal;
using arkin::hal::canopen::Eds;
using arkin::hal::canopen::EdsObject;
using arkin::hal::testing::DriveRig;

const char* access_of(OdEntry::Access a) {
  return a == OdEntry::kReadWrite ? "rw" : (a == OdEntry::kConst ? "const" : "ro");
}

// A default as the EDS writes it, evaluated for `node` ($NODEID+0x180 -> 0x180 + node).
std::uint32_t evaluate(const std::string& text, int node) {
  std::string t = text;
  std::uint32_t base = 0;
  if (t.rfind("$NODEID+", 0) == 0) {
    base = static_cast<std::uint32_t>(node);
    t = t.substr(8);
  }
  return base + static_cast<std::uint32_t>(std::stoll(t, nullptr, 0));
}

Eds generated_eds(const ArmModel& arm) {
  Eds eds;
  const std::string errors = canopen::parse_eds(write_drive_eds(arm.drives[0], arm, "x.eds"), "x.eds", eds);
  EXPECT_EQ(errors, "");
  return eds;
}

// The EDS against the drive, both ways, for the personality in `arm`.
void expect_eds_matches_drive(const ArmModel& arm) {
  const Eds eds = generated_eds(arm);
  DriveRig rig(arm);
  const ObjectDictionary& od = rig.node().dictionary();
  // A full dictionary would have dropped entries silently at start-up (ObjectDictionary::add fails).
  ASSERT_LT(od.entries().size(), limits::kMaxOdEntries);
  // Everything in the dictionary is in the EDS, with the same type, access and mapping.
  for (const OdEntry& e : od.entries()) {
    const EdsObject* o = eds.find(e.index, e.sub);
    ASSERT_NE(o, nullptr) << std::hex << e.index << ":" << int{e.sub} << " missing from the EDS";
    EXPECT_EQ(o->data_type, static_cast<std::uint16_t>(e.type)) << std::hex << e.index << ":" << int{e.sub};
    EXPECT_EQ(o->access, access_of(e.access)) << std::hex << e.index << ":" << int{e.sub};
    EXPECT_EQ(o->pdo_mapping, e.mappable) << std::hex << e.index << ":" << int{e.sub};
    EXPECT_EQ(o->name, e.name);
  }
  EXPECT_EQ(eds.objects.size(), od.entries().size());
  // Everything in the EDS is answered by an SDO upload, and a fixed or configurable default is the value.
  for (const EdsObject& o : eds.objects) {
    std::vector<std::uint8_t> bytes;
    const std::uint32_t abort = rig.upload_bytes(1, {o.index, o.sub}, bytes);
    ASSERT_EQ(abort, 0u) << std::hex << o.index << ":" << int{o.sub} << " " << canopen::describe_sdo_abort(abort);
    if (o.data_type == 0x0009) {
      EXPECT_EQ(std::string(bytes.begin(), bytes.end()), o.default_value);
    } else if (o.access != "ro") {  // ro objects are the drive's live values (statusword, position, ...)
      std::uint32_t v = 0;
      for (std::size_t i = 0; i < bytes.size(); ++i) v |= std::uint32_t{bytes[i]} << (8 * i);
      const int bits = 8 * static_cast<int>(bytes.size());
      const std::uint32_t mask = bits >= 32 ? 0xFFFFFFFFu : (1u << bits) - 1u;
      EXPECT_EQ(v, evaluate(o.default_value, 1) & mask) << std::hex << o.index << ":" << int{o.sub};
    }
  }
  // Nothing answers that the EDS does not list: probe every index of the communication and profile areas.
  for (std::uint32_t index = 0x1000; index <= 0x6FFF; ++index) {
    if (index >= 0x2100 && index < 0x6000) continue;  // manufacturer area beyond 0x20FF: nothing there
    std::uint32_t value = 0;
    std::uint32_t abort = rig.read(1, {static_cast<std::uint16_t>(index), 0}, value);
    if (abort == canopen::kAbortNoObject) {
      EXPECT_FALSE(eds.has_index(static_cast<std::uint16_t>(index))) << std::hex << index;
      continue;
    }
    EXPECT_TRUE(eds.has_index(static_cast<std::uint16_t>(index))) << std::hex << index << " answers, not in the EDS";
    for (int sub = 0; sub < 16; ++sub) {
      std::vector<std::uint8_t> bytes;
      abort = rig.upload_bytes(1, {static_cast<std::uint16_t>(index), static_cast<std::uint8_t>(sub)}, bytes);
      EXPECT_EQ(abort == 0, eds.find(static_cast<std::uint16_t>(index), static_cast<std::uint8_t>(sub)) != nullptr)
          << std::hex << index << ":" << sub;
    }
  }
}

TEST(DriveEds, CommittedFileIsWhatTheProgramWrites) {
  std::ifstream in(std::string(ARKIN_SOURCE_DIR) + "/hal/virtual_arm/arkin-arm.eds", std::ios::binary);
  ASSERT_TRUE(in) << "hal/virtual_arm/arkin-arm.eds";
  std::ostringstream committed;
  committed << in.rdbuf();
  const ArmModel arm = default_arm_model(1, 6);  // arkin-arm --eds FILE: the first node of --nodes 1-6
  EXPECT_EQ(committed.str(), write_drive_eds(arm.drives[0], arm, "arkin-arm.eds"))
      << "regenerate: build/release/bin/arkin-arm --eds hal/virtual_arm/arkin-arm.eds";
}

TEST(DriveEds, DescribesTheDefaultDrive) {
  const ArmModel arm = default_arm_model(1, 1);
  const Eds eds = generated_eds(arm);
  EXPECT_EQ(eds.vendor_number, arm.vendor_id);
  EXPECT_EQ(eds.product_number, arm.product_code);
  EXPECT_EQ(eds.product_name, "arkin-arm");
  ASSERT_NE(eds.find(0x1008, 0), nullptr);
  EXPECT_EQ(eds.find(0x1008, 0)->default_value, "arkin-arm");
  EXPECT_EQ(eds.find(0x1008, 0)->data_type, 0x0009);
  ASSERT_NE(eds.find(0x6502, 0), nullptr);
  EXPECT_EQ(eds.find(0x6502, 0)->default_value, "0x80");
  EXPECT_EQ(eds.find(0x1800, 1)->default_value, "$NODEID+0x80000180");
  EXPECT_TRUE(eds.find(0x1600, 1)->writable());
  EXPECT_FALSE(eds.find(0x6041, 0)->writable());
  EXPECT_TRUE(eds.find(0x6041, 0)->pdo_mapping);
  EXPECT_EQ(eds.find(0x60C2, 2)->default_value, "-3");
  expect_eds_matches_drive(arm);
}

TEST(DriveEds, EveryPersonalityHasAnEdsThatMatchesTheDrive) {
  for (const char* name : {"slow-transitions", "late-mode-display", "fixed-mapping", "fixed-mapping-other", "no-bootup",
                           "minimal-od", "lossy-tpdo"}) {
    SCOPED_TRACE(name);
    ArmModel arm = default_arm_model(1, 1);
    ASSERT_EQ(apply_profiles(name, arm), "");
    expect_eds_matches_drive(arm);
  }
  ArmModel minimal = default_arm_model(1, 1);
  ASSERT_EQ(apply_profiles("minimal-od", minimal), "");
  const Eds eds = generated_eds(minimal);
  for (std::uint16_t index : {0x60C2, 0x1016, 0x1008, 0x1009, 0x100A, 0x6502}) {
    EXPECT_FALSE(eds.has_index(index)) << std::hex << index;
  }
  EXPECT_EQ(eds.find(0x1018, 2), nullptr);
  EXPECT_NE(eds.find(0x1018, 1), nullptr);
  ArmModel fixed = default_arm_model(1, 1);
  ASSERT_EQ(apply_profiles("fixed-mapping", fixed), "");
  EXPECT_FALSE(generated_eds(fixed).find(0x1A00, 0)->writable());
  EXPECT_EQ(generated_eds(fixed).find(0x1A00, 2)->default_value, "0x60640020");
}

constexpr const char* kHandWritten =
    "\xEF\xBB\xBF; a drive as another tool writes it\r\n"
    "[FileInfo]\r\n"
    "FileName=other.eds\r\n"
    "[deviceinfo]\r\n"
    "vendorname=Some Drives Inc.\r\n"
    "VENDORNUMBER=0x0000004D\r\n"
    "ProductName=Servo 7\r\n"
    "ProductNumber=4711\r\n"
    "[MandatoryObjects]\r\n"
    "SupportedObjects=2\r\n"
    "1=0x1000\r\n"
    "2=4097\r\n"  // decimal 0x1001
    "[1000]\r\n"
    "ParameterName=Device type\r\n"
    "ObjectType=7\r\n"
    "DataType=0x0007\r\n"
    "AccessType=RO\r\n"
    "DefaultValue=0x00020192\r\n"
    "[1001]\r\n"
    "parametername=Error register\r\n"
    "datatype=0x0005 ; UNSIGNED8\r\n"
    "accesstype=ro\r\n"
    "pdomapping=1\r\n"
    ";[2000] commented out\r\n"
    "[1800]\r\n"
    "ParameterName=TPDO1 communication parameter\r\n"
    "ObjectType=0x9\r\n"
    "SubNumber=2\r\n"
    "[1800sub0]\r\n"
    "ParameterName=Highest sub-index supported\r\n"
    "DataType=0x0005\r\n"
    "AccessType=const\r\n"
    "DefaultValue=1\r\n"
    "[1800Sub1]\r\n"
    "ParameterName=COB-ID used by TPDO\r\n"
    "DataType=0x0007\r\n"
    "AccessType=rw\r\n"
    "DefaultValue=$NODEID+0x180\r\n"
    "ParameterValue=0x185\r\n"
    "[1A00]\r\n"  // not listed in any object list: read all the same
    "ParameterName=TPDO1 mapping\r\n"
    "ObjectType=0x8\r\n"
    "DataType=0x0007\r\n"
    "AccessType=rww\r\n"
    "CompactSubObj=3\r\n"
    "[6060]\r\n"
    "ParameterName=Modes of operation\r\n"
    "DataType=0x0002\r\n"
    "AccessType=wo\r\n"
    "ParameterValue=8\r\n"
    "[1A00Name]\r\n"
    "NrOfEntries=0\r\n";

TEST(EdsReader, ReadsWhatRealFilesContain) {
  Eds eds;
  ASSERT_EQ(canopen::parse_eds(kHandWritten, "other.eds", eds), "");
  EXPECT_EQ(eds.vendor_name, "Some Drives Inc.");
  EXPECT_EQ(eds.vendor_number, 0x4Du);
  EXPECT_EQ(eds.product_number, 4711u);
  ASSERT_NE(eds.find(0x1000, 0), nullptr);
  EXPECT_EQ(eds.find(0x1000, 0)->access, "ro") << "lower-cased";
  EXPECT_EQ(eds.find(0x1001, 0)->data_type, 0x0005) << "comment after the number";
  EXPECT_TRUE(eds.find(0x1001, 0)->pdo_mapping);
  EXPECT_EQ(eds.find(0x1800, 1)->default_value, "$NODEID+0x180") << "DefaultValue wins over ParameterValue";
  EXPECT_TRUE(eds.find(0x1800, 1)->writable());
  EXPECT_FALSE(eds.find(0x1800, 0)->writable());
  EXPECT_FALSE(eds.has_index(0x2000));
  // CompactSubObj=3: sub 0 is the count, subs 1..3 share the array's type and access.
  ASSERT_NE(eds.find(0x1A00, 3), nullptr);
  EXPECT_EQ(eds.find(0x1A00, 0)->default_value, "3");
  EXPECT_EQ(eds.find(0x1A00, 3)->access, "rww");
  EXPECT_TRUE(eds.find(0x1A00, 2)->writable());
  EXPECT_EQ(eds.find(0x1A00, 4), nullptr);
  EXPECT_EQ(eds.find(0x6060, 0)->default_value, "8") << "DCF ParameterValue when there is no DefaultValue";
  EXPECT_TRUE(eds.find(0x6060, 0)->writable());
  EXPECT_EQ(eds.objects.size(), 9u);
  EXPECT_EQ(eds.objects.front().index, 0x1000) << "sorted";
}

TEST(EdsReader, ProblemsNameFileAndLine) {
  Eds eds;
  const std::string bad =
      "[DeviceInfo]\n"
      "VendorNumber=0xZZ\n"  // 2
      "[OptionalObjects]\n"
      "SupportedObjects=1\n"
      "1=0x6502\n"         // 5: no section
      "[1000\n"            // 6
      "just some words\n"  // 7
      "[1001]\n"           // 8
      "ParameterName=Error register\n"
      "DataType=0x0005\n"
      "AccessType=readonly\n"  // 11
      "[1017]\n"               // 12: no DataType
      "ParameterName=Producer heartbeat time\n"
      "AccessType=rw\n"
      "[1001]\n";  // 15: repeated
  const std::string e = canopen::parse_eds(bad, "bad.eds", eds);
  EXPECT_NE(e.find("bad.eds:2: [DeviceInfo] VendorNumber: expected a number"), std::string::npos) << e;
  EXPECT_NE(e.find("bad.eds:5: [OptionalObjects] lists object 6502 but there is no [6502] section"), std::string::npos)
      << e;
  EXPECT_NE(e.find("bad.eds:6: section header without ']'"), std::string::npos) << e;
  EXPECT_NE(e.find("bad.eds:7: expected [section] or key=value"), std::string::npos) << e;
  EXPECT_NE(e.find("bad.eds:11: [1001] AccessType: expected ro, wo, rw, rwr, rww or const, got 'readonly'"),
            std::string::npos)
      << e;
  EXPECT_NE(e.find("bad.eds:12: [1017] has no DataType"), std::string::npos) << e;
  EXPECT_NE(e.find("bad.eds:15: section [1001] repeated (first at line 8)"), std::string::npos) << e;
  EXPECT_EQ(std::count(e.begin(), e.end(), '\n'), 7) << e;

  EXPECT_NE(canopen::parse_eds("", "empty.eds", eds).find("empty.eds:1: no [DeviceInfo] section"), std::string::npos);
  const std::string binary("\x00\xFF[\x01=\n\n]]]=[sub]\n[1000sub]\n[10", 30);
  EXPECT_NE(canopen::parse_eds(binary, "junk.bin", eds), "");
  EXPECT_NE(canopen::load_eds("/nonexistent/drive.eds", eds).find("/nonexistent/drive.eds:0: cannot open"),
            std::string::npos);
}

TEST(EdsReader, LoadsTheCommittedFile) {
  Eds eds;
  ASSERT_EQ(canopen::load_eds(std::string(ARKIN_SOURCE_DIR) + "/hal/virtual_arm/arkin-arm.eds", eds), "");
  EXPECT_TRUE(eds.has_index(0x6502));
  EXPECT_TRUE(eds.find(0x1017, 0)->writable());
}

}  // namespace
