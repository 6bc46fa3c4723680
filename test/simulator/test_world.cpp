// World loading (map_server YAML + image + the simulator's keys), each bad-input case, clearance.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include <mrpt/maps/COccupancyGridMap2D.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "uav_indoor_nav/simulator/world.h"

using uav_indoor_nav::simulator::Cell;
using uav_indoor_nav::simulator::World;
using uav_indoor_nav::simulator::WorldError;

namespace {

std::string dir() {
  static const std::string d = [] {
    std::string t = ::testing::TempDir() + "uav_world_test_" + std::to_string(::getpid());
    std::filesystem::create_directories(t);
    return t;
  }();
  return d;
}

// 10 x 6 m room (0.05 m cells), 0.2 m walls, origin (-1, -2); a 0.5 m pillar centred at (3, 1).
void writeRoom(const std::string& pgm = "room.pgm") {
  cv::Mat img(120, 200, CV_8U, cv::Scalar(254));
  img.colRange(0, 4).setTo(0);  // 4 px = 0.2 m walls on every side
  img.colRange(196, 200).setTo(0);
  img.rowRange(0, 4).setTo(0);
  img.rowRange(116, 120).setTo(0);
  // pillar: x in [2.75, 3.25] -> cols 75..84; y in [0.75, 1.25] -> rows from the top: (4 - 1.25)/0.05 = 55..64
  cv::rectangle(img, cv::Rect(75, 55, 10, 10), cv::Scalar(0), cv::FILLED);
  cv::rectangle(img, cv::Rect(150, 20, 10, 10), cv::Scalar(205), cv::FILLED);  // unknown block
  cv::imwrite(dir() + "/" + pgm, img);
  cv::Mat tex(64, 64, CV_8UC3);
  cv::randu(tex, 0, 255);
  cv::imwrite(dir() + "/tex.png", tex);
}

std::string writeYaml(const std::string& name, const std::string& body) {
  const std::string p = dir() + "/" + name;
  std::ofstream(p) << body;
  return p;
}

const char* kGood =
    "image: room.pgm\nresolution: 0.05\norigin: [-1.0, -2.0, 0.0]\nnegate: 0\n"
    "occupied_thresh: 0.65\nfree_thresh: 0.196\n";

std::string loadError(const std::string& yaml) {
  try {
    World::load(yaml);
  } catch (const WorldError& e) {
    return e.what();
  }
  return "";
}

void expectOneLineError(const std::string& yaml, const std::string& needle) {
  const std::string msg = loadError(yaml);
  ASSERT_FALSE(msg.empty()) << "no error for " << yaml;
  EXPECT_NE(msg.find(needle), std::string::npos) << msg;
  EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
}

}  // namespace

TEST(World, LoadsMapServerYamlAndExtraKeys) {
  writeRoom();
  const std::string y = writeYaml("good.yaml", std::string(kGood) +
                                                   "start_pose: [1.0, 0.5, 0.3]\nfloor_texture: tex.png\n"
                                                   "floor_texture_size: 1.5\nwall_height: 2.5\n");
  const World w = World::load(y);
  EXPECT_DOUBLE_EQ(w.resolution(), 0.05);
  EXPECT_EQ(w.widthCells(), 200);
  EXPECT_EQ(w.heightCells(), 120);
  EXPECT_NEAR(w.widthM(), 10.0, 1e-9);
  EXPECT_DOUBLE_EQ(w.start_pose.x, 1.0);
  EXPECT_DOUBLE_EQ(w.start_pose.yaw, 0.3);
  EXPECT_DOUBLE_EQ(w.floor_texture_size, 1.5);
  EXPECT_DOUBLE_EQ(w.wall_height, 2.5);
  EXPECT_EQ(w.floor_texture.cols, 64);
  // Cells: walls at the border, pillar, unknown block, free inside. Lower-left corner = origin.
  EXPECT_EQ(w.cellAt(-0.95, -1.95), Cell::Occupied);
  EXPECT_EQ(w.cellAt(8.95, 3.95), Cell::Occupied);
  EXPECT_EQ(w.cellAt(3.0, 1.0), Cell::Occupied);
  EXPECT_EQ(w.cellAt(2.7, 1.0), Cell::Free);
  EXPECT_EQ(w.cellAt(6.75, 2.75), Cell::Unknown);  // cols 150..159, rows 20..29
  EXPECT_EQ(w.cellAt(0.0, 0.0), Cell::Free);
  EXPECT_EQ(w.cellAt(-1.5, 0.0), Cell::Unknown);   // outside
  // MRPT grid in the grid frame (map minus origin): value = probability of free.
  const auto& g = w.gridMap();
  EXPECT_NEAR(g.getPos(1.0f, 2.0f), 1.0f, 0.02f);          // map (0, 0): free
  EXPECT_NEAR(g.getPos(4.0f, 3.0f), 0.0f, 0.02f);          // map (3, 1): pillar
  EXPECT_NEAR(g.getPos(7.75f, 4.75f), 0.5f, 0.02f);        // unknown
}

TEST(World, DefaultsWithoutOptionalKeys) {
  writeRoom();
  const World w = World::load(writeYaml("plain.yaml", kGood));
  EXPECT_NEAR(w.start_pose.x, 4.0, 1e-9);  // map centre
  EXPECT_NEAR(w.start_pose.y, 1.0, 1e-9);
  EXPECT_TRUE(w.floor_texture.empty());
  EXPECT_GT(w.wall_height, 0.0);
}

TEST(World, NegateInvertsTheImage) {
  writeRoom();
  cv::Mat img = cv::imread(dir() + "/room.pgm", cv::IMREAD_GRAYSCALE);
  cv::imwrite(dir() + "/room_neg.pgm", 255 - img);
  std::string body = kGood;
  body.replace(body.find("room.pgm"), 8, "room_neg.pgm");
  body.replace(body.find("negate: 0"), 9, "negate: 1");
  const World w = World::load(writeYaml("neg.yaml", body));
  EXPECT_EQ(w.cellAt(3.0, 1.0), Cell::Occupied);
  EXPECT_EQ(w.cellAt(0.0, 0.0), Cell::Free);
}

TEST(World, FloorTextureOverride) {
  writeRoom();
  cv::Mat tex(32, 48, CV_8UC3, cv::Scalar(10, 20, 30));
  cv::imwrite(dir() + "/other.png", tex);
  const World w = World::load(writeYaml("ov.yaml", std::string(kGood) + "floor_texture: tex.png\n"), dir() + "/other.png");
  EXPECT_EQ(w.floor_texture.cols, 48);
  const std::string msg = [&] {
    try {
      World::load(dir() + "/ov.yaml", dir() + "/nope.png");
    } catch (const WorldError& e) {
      return std::string(e.what());
    }
    return std::string();
  }();
  EXPECT_NE(msg.find("nope.png"), std::string::npos) << msg;
}

TEST(World, BadFilesGiveOneClearLine) {
  writeRoom();
  const std::string g = kGood;
  auto without = [&](const std::string& key) {
    std::string b = g;
    const auto s = b.find(key + ":");
    b.erase(s, b.find('\n', s) - s + 1);
    return b;
  };
  auto with = [&](const std::string& key, const std::string& value) {
    std::string b = g;
    const auto s = b.find(key + ":");
    const auto e = b.find('\n', s);
    b.replace(s, e - s, key + ": " + value);
    return b;
  };
  expectOneLineError(dir() + "/does_not_exist.yaml", "cannot be opened");
  expectOneLineError(writeYaml("bad_yaml.yaml", "image: [unclosed\n"), "not valid YAML");
  expectOneLineError(writeYaml("scalar.yaml", "just a string\n"), "not a YAML map");
  expectOneLineError(writeYaml("no_image.yaml", without("image")), "missing key 'image'");
  expectOneLineError(writeYaml("no_res.yaml", without("resolution")), "missing key 'resolution'");
  expectOneLineError(writeYaml("no_origin.yaml", without("origin")), "origin");
  expectOneLineError(writeYaml("no_neg.yaml", without("negate")), "missing key 'negate'");
  expectOneLineError(writeYaml("no_occ.yaml", without("occupied_thresh")), "occupied_thresh");
  expectOneLineError(writeYaml("res_type.yaml", with("resolution", "fine")), "wrong type");
  expectOneLineError(writeYaml("res_neg.yaml", with("resolution", "-0.05")), "resolution");
  expectOneLineError(writeYaml("origin_short.yaml", with("origin", "[1.0, 2.0]")), "list of 3");
  expectOneLineError(writeYaml("origin_str.yaml", with("origin", "[a, b, c]")), "list of 3");
  expectOneLineError(writeYaml("origin_rot.yaml", with("origin", "[0.0, 0.0, 0.5]")), "rotated");
  expectOneLineError(writeYaml("res_fine.yaml", with("resolution", "0.005")), "outside the supported");
  expectOneLineError(writeYaml("res_coarse.yaml", with("resolution", "0.8")), "outside the supported");
  expectOneLineError(writeYaml("mode_bad.yaml", g + "mode: fuzzy\n"), "trinary, scale or raw");
  expectOneLineError(writeYaml("neg2.yaml", with("negate", "2")), "negate");
  expectOneLineError(writeYaml("occ_range.yaml", with("occupied_thresh", "1.5")), "occupied_thresh' must be in [0, 1]");
  expectOneLineError(writeYaml("free_range.yaml", with("free_thresh", "-0.1")), "free_thresh' must be in [0, 1]");
  expectOneLineError(writeYaml("thr_order.yaml", with("free_thresh", "0.7")), "smaller");
  expectOneLineError(writeYaml("img_missing.yaml", with("image", "missing.pgm")), "missing.pgm");
  std::ofstream(dir() + "/garbage.pgm") << "this is not an image";
  expectOneLineError(writeYaml("img_garbage.yaml", with("image", "garbage.pgm")), "not a readable");
  cv::imwrite(dir() + "/tiny.pgm", cv::Mat(1, 1, CV_8U, cv::Scalar(255)));
  expectOneLineError(writeYaml("img_empty.yaml", with("image", "tiny.pgm")), "empty");
  expectOneLineError(writeYaml("tex_missing.yaml", g + "floor_texture: nope.png\n"), "nope.png");
  expectOneLineError(writeYaml("tex_size.yaml", g + "floor_texture_size: 0\n"), "floor_texture_size");
  expectOneLineError(writeYaml("wall_h.yaml", g + "wall_height: tall\n"), "wall_height");
  expectOneLineError(writeYaml("start_wall.yaml", g + "start_pose: [3.0, 1.0, 0.0]\n"), "start_pose");
  expectOneLineError(writeYaml("start_bad.yaml", g + "start_pose: 3\n"), "start_pose");
  // Every message names the file.
  const std::string m = loadError(dir() + "/res_neg.yaml");
  EXPECT_NE(m.find("res_neg.yaml"), std::string::npos) << m;
}

TEST(World, ClearanceMatchesBruteForce) {
  writeRoom();
  const World w = World::load(writeYaml("clear.yaml", kGood));
  // Analytic: inner wall faces at x = -0.8, x = 8.8, y = -1.8, y = 3.8; pillar [2.75,3.25]x[0.75,1.25].
  EXPECT_NEAR(w.clearance(0.0, 1.0), 0.8, 1e-6);
  EXPECT_NEAR(w.clearance(2.0, 1.0), 0.75, 1e-6);
  EXPECT_NEAR(w.clearance(2.5, 0.5), std::hypot(0.25, 0.25), 1e-6);
  EXPECT_DOUBLE_EQ(w.clearance(3.0, 1.0), 0.0);
  EXPECT_DOUBLE_EQ(w.clearance(-5.0, 1.0), 0.0);
  // Brute force over every occupied cell at random points.
  cv::RNG rng(7);
  for (int k = 0; k < 200; ++k) {
    const double x = rng.uniform(-0.8, 8.8), y = rng.uniform(-1.8, 3.8);
    double best = 1e9;
    for (int r = 0; r < w.heightCells(); ++r)
      for (int c = 0; c < w.widthCells(); ++c) {
        if (w.cells().at<unsigned char>(r, c) != static_cast<unsigned char>(Cell::Occupied)) continue;
        const double x0 = w.originX() + c * 0.05, y0 = w.originY() + (w.heightCells() - 1 - r) * 0.05;
        const double dx = std::max({x0 - x, 0.0, x - x0 - 0.05}), dy = std::max({y0 - y, 0.0, y - y0 - 0.05});
        best = std::min(best, std::hypot(dx, dy));
      }
    // The labelled distance transform (5x5 mask) is exact to well under a cell here.
    EXPECT_NEAR(w.clearance(x, y), best, 0.02) << x << ", " << y;
  }
}

TEST(World, NoOccupiedCellsMeansInfiniteClearance) {
  const World w(cv::Mat(10, 10, CV_8U, cv::Scalar(static_cast<int>(Cell::Free))), 0.1, 0.0, 0.0);
  EXPECT_TRUE(std::isinf(w.clearance(0.5, 0.5)));
}

// mode trinary | scale | raw as map_server reads them (grey, grey + alpha).
TEST(World, MapModes) {
  using uav_indoor_nav::simulator::classifyCells;
  const cv::Mat grey = (cv::Mat_<unsigned char>(1, 5) << 0, 50, 205, 254, 255);
  const cv::Mat tri = classifyCells(grey, "trinary", false, 0.65, 0.196);
  EXPECT_EQ(tri.at<unsigned char>(0), static_cast<unsigned char>(Cell::Occupied));
  EXPECT_EQ(tri.at<unsigned char>(1), static_cast<unsigned char>(Cell::Occupied));  // p = 0.80
  EXPECT_EQ(tri.at<unsigned char>(2), static_cast<unsigned char>(Cell::Unknown));   // p = 0.196
  EXPECT_EQ(tri.at<unsigned char>(3), static_cast<unsigned char>(Cell::Free));
  // raw: the value is the occupancy in percent, 255 (-1) unknown.
  const cv::Mat rawv = (cv::Mat_<unsigned char>(1, 5) << 0, 10, 50, 100, 255);
  const cv::Mat raw = classifyCells(rawv, "raw", false, 0.65, 0.196);
  EXPECT_EQ(raw.at<unsigned char>(0), static_cast<unsigned char>(Cell::Free));
  EXPECT_EQ(raw.at<unsigned char>(1), static_cast<unsigned char>(Cell::Free));
  EXPECT_EQ(raw.at<unsigned char>(2), static_cast<unsigned char>(Cell::Unknown));
  EXPECT_EQ(raw.at<unsigned char>(3), static_cast<unsigned char>(Cell::Occupied));
  EXPECT_EQ(raw.at<unsigned char>(4), static_cast<unsigned char>(Cell::Unknown));
  // scale: a transparent pixel is unknown, an opaque one as trinary.
  cv::Mat ga(1, 2, CV_8UC2);
  ga.at<cv::Vec2b>(0) = cv::Vec2b(254, 0);
  ga.at<cv::Vec2b>(1) = cv::Vec2b(254, 255);
  const cv::Mat sc = classifyCells(ga, "scale", false, 0.65, 0.196);
  EXPECT_EQ(sc.at<unsigned char>(0), static_cast<unsigned char>(Cell::Unknown));
  EXPECT_EQ(sc.at<unsigned char>(1), static_cast<unsigned char>(Cell::Free));
  // The same room written as a raw image loads to the same cells as the trinary one.
  writeRoom();
  cv::Mat img = cv::imread(dir() + "/room.pgm", cv::IMREAD_GRAYSCALE), r(img.size(), CV_8U);
  for (int i = 0; i < img.rows; ++i)
    for (int j = 0; j < img.cols; ++j) {
      const unsigned char v = img.at<unsigned char>(i, j);
      r.at<unsigned char>(i, j) = v == 0 ? 100 : (v == 254 ? 0 : 255);
    }
  cv::imwrite(dir() + "/room_raw.png", r);
  std::string body = kGood;
  body.replace(body.find("room.pgm"), 8, "room_raw.png");
  const World wr = World::load(writeYaml("raw.yaml", body + "mode: raw\n"));
  const World wt = World::load(writeYaml("tri.yaml", std::string(kGood) + "mode: trinary\n"));
  EXPECT_EQ(cv::countNonZero(wr.cells() != wt.cells()), 0);
}

// Resolutions 0.02 and 0.2 m: the same room at both gives the same clearance (to a cell).
TEST(World, FineAndCoarseResolution) {
  for (const double res : {0.02, 0.2}) {
    const int w = static_cast<int>(std::lround(10.0 / res)), h = static_cast<int>(std::lround(6.0 / res));
    const int t = std::max(1, static_cast<int>(std::lround(0.2 / res)));
    cv::Mat img(h, w, CV_8U, cv::Scalar(254));
    img.colRange(0, t).setTo(0);
    img.colRange(w - t, w).setTo(0);
    img.rowRange(0, t).setTo(0);
    img.rowRange(h - t, h).setTo(0);
    const std::string pgm = "room_" + std::to_string(w) + ".pgm";
    cv::imwrite(dir() + "/" + pgm, img);
    const World world = World::load(writeYaml(
        "res_" + std::to_string(w) + ".yaml", "image: " + pgm + "\nresolution: " + std::to_string(res) +
                                                  "\norigin: [0.0, 0.0, 0.0]\nnegate: 0\noccupied_thresh: 0.65\n"
                                                  "free_thresh: 0.196\n"));
    EXPECT_EQ(world.widthCells(), w);
    EXPECT_NEAR(world.clearance(2.0, 3.0), 1.8, res);  // inner wall face at x = 0.2
    EXPECT_NEAR(world.clearance(5.0, 1.0), 0.8, res);
    EXPECT_EQ(world.cellAt(0.05, 3.0), Cell::Occupied);
  }
}

// Every shipped world loads, its start pose is free and at least 0.6 m from an obstacle.
TEST(World, ShippedWorldsLoad) {
  const std::string worlds = (std::filesystem::path(__FILE__).parent_path() / "../../worlds").string();
  for (const char* name : {"hall", "corridor_loop", "l_room", "lab_ring", "lobby", "uni_corridor", "office"}) {
    const World w = World::load(worlds + "/" + name + ".yaml");
    EXPECT_EQ(w.cellAt(w.start_pose.x, w.start_pose.y), Cell::Free) << name;
    EXPECT_GE(w.clearance(w.start_pose.x, w.start_pose.y), 0.6) << name;
  }
}
