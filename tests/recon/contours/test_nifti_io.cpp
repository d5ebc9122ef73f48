// NIfTI label maps (recon/contours/nifti_io.h): what is written is read
// back exactly, right- and left-handed (qfac -1), 3D and 4D, plain and
// gzipped; files written byte by byte check the reader's use of the sform,
// the qform, RAS to LPS, units and the slice order independently of VTK's
// writer (tests/cli/nifti_crosscheck.sh checks both against nibabel).
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "recon/contours/contour_io.h"
#include "recon/contours/nifti_io.h"
#include "rvbench/errors.h"
#include "scratch.h"

using namespace rvbench;
using namespace rvbench::recon;
namespace fs = std::filesystem;
using Eigen::Vector3d;

namespace {

LabelVolume volume(bool left_handed, int frames) {
  LabelVolume v;
  v.size = {12, 9, 4};
  v.frames = frames;
  const Eigen::Matrix3d r =
      Eigen::AngleAxisd(0.7, Vector3d(1, 0.2, -0.4).normalized()).toRotationMatrix();
  v.voxel_to_patient.block<3, 1>(0, 0) = r.col(0) * 1.4;
  v.voxel_to_patient.block<3, 1>(0, 1) = r.col(1) * 1.7;
  v.voxel_to_patient.block<3, 1>(0, 2) = r.col(2) * (left_handed ? -10.0 : 10.0);
  v.voxel_to_patient.block<3, 1>(0, 3) = Vector3d(-31.5, 80.25, -12);
  v.frame_interval_ms = frames > 1 ? 33.5 : 0;
  v.labels.resize(static_cast<std::size_t>(12 * 9 * 4 * frames));
  for (std::size_t q = 0; q < v.labels.size(); ++q)
    v.labels[q] = static_cast<std::int32_t>((q * 7919) % 5) - (q % 11 == 0 ? 300 : 0);
  return v;
}

// A NIfTI-1 header (348 bytes, little-endian) with int16 data.
struct Header {
  std::vector<char> bytes = std::vector<char>(352, 0);
  template <class T>
  void put(int offset, T value) {
    std::memcpy(bytes.data() + offset, &value, sizeof value);
  }
};

// nx x ny x nz int16, labels 1 on voxel (i, j, k) = (1, 2, k), 0 elsewhere.
void write_raw_nifti(const fs::path& path, const Header& h, int nx, int ny, int nz) {
  std::ofstream out(path, std::ios::binary);
  out.write(h.bytes.data(), static_cast<std::streamsize>(h.bytes.size()));
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        const std::int16_t v = (i == 1 && j == 2) ? static_cast<std::int16_t>(k + 1) : 0;
        out.write(reinterpret_cast<const char*>(&v), 2);
      }
}

Header base_header(int nx, int ny, int nz) {
  Header h;
  h.put<std::int32_t>(0, 348);
  const std::int16_t dim[8] = {3,
                               static_cast<std::int16_t>(nx),
                               static_cast<std::int16_t>(ny),
                               static_cast<std::int16_t>(nz),
                               1,
                               1,
                               1,
                               1};
  for (int d = 0; d < 8; ++d) h.put<std::int16_t>(40 + 2 * d, dim[d]);
  h.put<std::int16_t>(70, 4);   // INT16
  h.put<std::int16_t>(72, 16);  // bitpix
  h.put<float>(108, 352.0f);    // vox_offset
  std::memcpy(h.bytes.data() + 344, "n+1\0", 4);
  return h;
}

}  // namespace

TEST(NiftiIo, WhatIsWrittenIsReadBack) {
  const fs::path dir = test_support::scratch_dir("nifti");
  for (const bool left : {false, true})
    for (const int frames : {1, 3})
      for (const char* ext : {".nii", ".nii.gz"}) {
        const LabelVolume v = volume(left, frames);
        const fs::path p =
            dir / (std::string(left ? "left" : "right") + std::to_string(frames) + ext);
        write_nifti_label_volume(p, v);
        const LabelVolume w = read_nifti_label_volume(p);
        SCOPED_TRACE(p.string());
        EXPECT_EQ(w.size, v.size);
        EXPECT_EQ(w.frames, v.frames);
        EXPECT_EQ(w.labels, v.labels);
        // The header stores floats: 1e-4 mm on coordinates of 100 mm.
        EXPECT_LT((w.voxel_to_patient - v.voxel_to_patient).cwiseAbs().maxCoeff(), 1e-4);
        EXPECT_NEAR(w.frame_interval_ms, v.frame_interval_ms, 1e-4);
      }
  // No temporary left behind; the gzipped file is one.
  for (const auto& e : fs::directory_iterator(dir))
    EXPECT_EQ(e.path().filename().string().find(".tmp-"), std::string::npos) << e.path();
  LabelVolume too_big = volume(false, 1);
  too_big.labels[5] = 40000;
  EXPECT_THROW(write_nifti_label_volume(dir / "big.nii", too_big), InvalidInputError);
  EXPECT_FALSE(fs::exists(dir / "big.nii"));
  EXPECT_THROW(write_nifti_label_volume(dir / "name.img", volume(false, 1)), InvalidInputError);
  fs::remove_all(dir);
}

TEST(NiftiIo, SformQformUnitsAndRasToLps) {
  // Written byte by byte (no VTK): 5 x 4 x 3 voxels, label k + 1 at voxel
  // (1, 2, k). Patient position of voxel (i, j, k) = LPS(transform (i, j, k, 1)).
  const fs::path dir = test_support::scratch_dir("nifti");
  const int nx = 5, ny = 4, nz = 3;
  auto check = [&](const fs::path& p, const Eigen::Matrix4d& ras_mm) {
    const LabelVolume v = read_nifti_label_volume(p);
    SCOPED_TRACE(p.filename().string());
    const Eigen::Matrix4d lps = Eigen::Vector4d(-1, -1, 1, 1).asDiagonal() * ras_mm;
    EXPECT_LT((v.voxel_to_patient - lps).cwiseAbs().maxCoeff(), 1e-4) << v.voxel_to_patient;
    for (int k = 0; k < nz; ++k) EXPECT_EQ(v.at(1, 2, k), k + 1);
  };
  // sform (code 1) with metres as the unit: 1.5 mm pixels, 8 mm slices.
  Header s = base_header(nx, ny, nz);
  s.put<std::int16_t>(254, 1);
  s.put<char>(123, 1);  // NIFTI_UNITS_METER
  const float srow[3][4] = {
      {-0.0015f, 0, 0, 0.01f}, {0, 0, 0.008f, -0.02f}, {0, 0.0015f, 0, 0.03f}};  // coronal-ish
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) s.put<float>(280 + 16 * r + 4 * c, srow[r][c]);
  write_raw_nifti(dir / "sform-metres.nii", s, nx, ny, nz);
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) m(r, c) = 1000.0 * srow[r][c];
  check(dir / "sform-metres.nii", m);

  // qform only, qfac = -1 (pixdim[0]): a left-handed voxel grid. Quaternion
  // of a 90 degree rotation about z: (b, c, d) = (0, 0, sin 45).
  Header q = base_header(nx, ny, nz);
  q.put<std::int16_t>(252, 2);
  q.put<char>(123, 2);  // mm
  const float pix[8] = {-1, 1.25f, 1.75f, 9, 0, 0, 0, 0};
  for (int d = 0; d < 8; ++d) q.put<float>(76 + 4 * d, pix[d]);
  q.put<float>(264, static_cast<float>(std::sqrt(0.5)));
  q.put<float>(268, 4.0f);
  q.put<float>(272, -7.0f);
  q.put<float>(276, 22.0f);
  write_raw_nifti(dir / "qform-left.nii", q, nx, ny, nz);
  Eigen::Matrix3d rot;
  rot << 0, -1, 0, 1, 0, 0, 0, 0, 1;
  Eigen::Matrix4d mq = Eigen::Matrix4d::Identity();
  mq.topLeftCorner<3, 3>() = rot * Eigen::Vector3d(1.25, 1.75, -9).asDiagonal();
  mq.block<3, 1>(0, 3) = Vector3d(4, -7, 22);
  check(dir / "qform-left.nii", mq);

  // Both, of one handedness: the sform wins over a different qform.
  Header both = q;
  both.put<float>(76, 1.0f);  // qfac +1: right-handed, as the sform
  both.put<std::int16_t>(254, 1);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) both.put<float>(280 + 16 * r + 4 * c, srow[r][c] * 1000);
  write_raw_nifti(dir / "both.nii", both, nx, ny, nz);
  check(dir / "both.nii", m);
  // Of opposite handedness VTK's reader cannot order the slices for both:
  // an error that says so, not a guess.
  Header flipped = both;
  flipped.put<float>(76, -1.0f);
  write_raw_nifti(dir / "flipped.nii", flipped, nx, ny, nz);
  try {
    read_nifti_label_volume(dir / "flipped.nii");
    ADD_FAILURE() << "no error";
  } catch (const InvalidInputError& e) {
    EXPECT_NE(std::string(e.what()).find("flipped.nii"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("flipped compared to"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

TEST(NiftiIo, ReadContoursNeedsAMappingForLabelMaps) {
  const fs::path dir = test_support::scratch_dir("nifti");
  LabelVolume v = volume(false, 1);
  for (auto& l : v.labels) l = 0;
  for (int k = 0; k < 4; ++k)
    for (int j = 2; j < 6; ++j)
      for (int i = 3; i < 9; ++i) v.labels[v.index(i, j, k, 0)] = 1;
  write_nifti_label_volume(dir / "rv.nii.gz", v);
  try {
    read_contours(dir / "rv.nii.gz");
    ADD_FAILURE() << "no error";
  } catch (const InvalidInputError& e) {
    EXPECT_NE(std::string(e.what()).find("--labels"), std::string::npos) << e.what();
  }
  InputOptions options;
  options.labels = "RV=1";
  const ContourSet set = read_contours(dir / "rv.nii.gz", options);
  ASSERT_EQ(set.frames.size(), 1u);
  ASSERT_EQ(set.frames[0].slices.size(), 4u);
  EXPECT_EQ(set.frames[0].slices[3].contours.size(), 1u);
  EXPECT_THROW(read_nifti_label_volume(dir / "missing.nii"), IoError);
  fs::remove_all(dir);
}
