// SPDX-License-Identifier: MIT
// D435 discovery on the fake sysfs tree: grouping, roles, link speed, selection, failures.
#include <gtest/gtest.h>

#include <cstring>

#include "drivers/d435_discovery.h"
#include "test_device.h"

namespace cuboid {
namespace {

TEST(Discovery, FindsDepthAndColourNodesOfOneCamera) {
  auto sys = test::makeFakeD435();
  D435List list;
  ASSERT_TRUE(discoverD435(*sys, list).isOk());
  ASSERT_EQ(list.count, 1);  // the Logitech webcam (046D) is not a D435
  const D435Camera& c = list.cameras[0];
  EXPECT_STREQ(c.depthNode, "/dev/video0");
  EXPECT_STREQ(c.colorNode, "/dev/video4");
  EXPECT_EQ(c.pid, kD435Pid);
  EXPECT_EQ(c.videoNodes, 6);
  EXPECT_EQ(c.irNodes, 1);
  EXPECT_EQ(c.metaNodes, 3);
  EXPECT_TRUE(c.usb3);
  EXPECT_STREQ(c.usbVersion, "3.20");
  EXPECT_EQ(c.speedMbps, 5000);
  EXPECT_STREQ(c.serial, "FAKE00D43501");
  EXPECT_STREQ(c.usbPath, "/sys/devices/pci0000:00/0000:00:14.0/usb2/2-4");
  EXPECT_TRUE(c.complete());
  EXPECT_EQ(sys->openDeviceFds(), 0);  // discovery closes what it opened
}

TEST(Discovery, ReportsAUsb2Link) {
  auto sys = test::makeFakeD435();
  sys->setUsb2(true);
  D435List list;
  ASSERT_TRUE(discoverD435(*sys, list).isOk());
  ASSERT_EQ(list.count, 1);
  EXPECT_FALSE(list.cameras[0].usb3);
  EXPECT_STREQ(list.cameras[0].usbVersion, "2.10");
  EXPECT_EQ(list.cameras[0].speedMbps, 480);
}

TEST(Discovery, SelectsByAnyNodeSerialOrPath) {
  auto sys = test::makeFakeD435();
  D435List list;
  ASSERT_TRUE(discoverD435(*sys, list).isOk());
  EXPECT_EQ(selectCamera(list, "auto").value(), 0);
  EXPECT_EQ(selectCamera(list, nullptr).value(), 0);
  EXPECT_EQ(selectCamera(list, "/dev/video2").value(), 0);  // the IR node selects its camera
  EXPECT_EQ(selectCamera(list, "FAKE00D43501").value(), 0);
  EXPECT_EQ(selectCamera(list, "/sys/devices/pci0000:00/0000:00:14.0/usb2/2-4").value(), 0);
  Result<int> other = selectCamera(list, "/dev/video6");
  ASSERT_FALSE(other.isOk());
  EXPECT_EQ(other.status().code(), Errc::NotFound);
  EXPECT_NE(std::strstr(other.status().message(), "\"/dev/video6\" is not a node"), nullptr);
}

TEST(Discovery, NoCameraIsNotAnErrorButSelectionSaysWhy) {
  fake::FakeSys empty;
  D435List list;
  ASSERT_TRUE(discoverD435(empty, list).isOk());
  EXPECT_EQ(list.count, 0);
  Result<int> r = selectCamera(list, "auto");
  ASSERT_FALSE(r.isOk());
  EXPECT_NE(std::strstr(r.status().message(), "no RealSense D435/D435i found"), nullptr);
}

TEST(Discovery, PermissionProblemsAreNamed) {
  auto sys = test::makeFakeD435();
  sys->faults.denyOpen = true;
  D435List list;
  ASSERT_TRUE(discoverD435(*sys, list).isOk());
  ASSERT_EQ(list.count, 1);
  EXPECT_FALSE(list.cameras[0].complete());
  EXPECT_NE(std::strstr(list.cameras[0].problem, "/dev/video0: open: EACCES"), nullptr) << list.cameras[0].problem;
  Result<int> r = selectCamera(list, "auto");
  ASSERT_FALSE(r.isOk());
  EXPECT_NE(std::strstr(r.status().message(), "EACCES"), nullptr) << r.status().message();
}

}  // namespace
}  // namespace cuboid
