// NIfTI-1 label maps with VTK's NIfTI reader and writer; the geometry from
// the raw header by the NIfTI-1 rules (see nifti_io.h).
#include "recon/contours/nifti_io.h"

#include <unistd.h>
#include <vtkDataArray.h>
#include <vtkImageData.h>
#include <vtkMatrix4x4.h>
#include <vtkNIFTIImageHeader.h>
#include <vtkNIFTIImageReader.h>
#include <vtkNIFTIImageWriter.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkShortArray.h>
#include <zlib.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <vector>

#include "rvbench/errors.h"
#include "rvbench/vtk_error_capture.h"

namespace rvbench::recon {
namespace fs = std::filesystem;
using Eigen::Matrix3d;
using Eigen::Matrix4d;
using Eigen::Vector3d;

namespace {
// 2^30 labels: 4 GiB as int32 (a 4D cine of 512 x 512 x 20 slices x 30
// frames is 1.6e8).
constexpr std::uintmax_t kMaxLabelVoxels = std::uintmax_t{1} << 30;
}  // namespace

bool is_nifti_path(const fs::path& path) {
  const std::string name = path.filename().string();
  auto ends = [&](const std::string& e) {
    return name.size() > e.size() && name.compare(name.size() - e.size(), e.size(), e) == 0;
  };
  return ends(".nii") || ends(".nii.gz");
}

namespace {

// NIfTI-1 datatype codes (nifti1.h) that hold one real number per voxel.
bool real_scalar_datatype(int code) {
  switch (code) {
    case 2:     // UINT8
    case 4:     // INT16
    case 8:     // INT32
    case 16:    // FLOAT32
    case 64:    // FLOAT64
    case 256:   // INT8
    case 512:   // UINT16
    case 768:   // UINT32
    case 1024:  // INT64
    case 1280:  // UINT64
      return true;
    default:
      return false;
  }
}

// Bits per voxel of a datatype code; 0 for an unknown code.
int bits_of(int code) {
  switch (code) {
    case 2:
    case 256:
      return 8;
    case 4:
    case 512:
      return 16;
    case 8:
    case 16:
    case 768:
      return 32;
    case 32:
    case 64:
    case 1024:
    case 1280:
      return 64;  // COMPLEX64 is 64 bits too
    case 128:
      return 24;  // RGB24
    case 1536:
    case 1792:
      return 128;  // FLOAT128, COMPLEX128
    case 2048:
      return 256;  // COMPLEX256
    case 2304:
      return 32;  // RGBA32
    default:
      return 0;
  }
}

// The header's fields checked before VTK's reader sees them: it trusts
// them (a crafted datatype made vtkNIFTIImageReader::RequestInformation
// read out of bounds under the fuzzer). Reads NIfTI-1 (348 bytes) and
// NIfTI-2 (540), either byte order, plain or gzipped (gzread reads both).
void check_raw_header(const fs::path& path, const std::string& at) {
  unsigned char h[540] = {};
  gzFile f = gzopen(path.c_str(), "rb");
  if (!f) throw IoError(at + " cannot be opened");
  const int got = gzread(f, h, sizeof h);
  gzclose_r(f);
  bool swap = false;
  // The field of type T at byte `o`, in the file's byte order.
  auto field = [&]<class T>(int o, T) {
    unsigned char b[sizeof(T)];
    std::memcpy(b, h + o, sizeof(T));
    if (swap) std::reverse(b, b + sizeof(T));
    T v;
    std::memcpy(&v, b, sizeof(T));
    return v;
  };
  auto i16 = [&](int o) { return field(o, std::int16_t{}); };
  auto i64 = [&](int o) { return field(o, std::int64_t{}); };
  if (got < 348) throw InvalidInputError(at + ": not a NIfTI file (shorter than a header)");
  int version = 0;
  for (const bool swapped : {true, false}) {
    swap = swapped;
    const std::int32_t size = field(0, std::int32_t{});
    if (size == 348 || size == 540) {
      version = size == 348 ? 1 : 2;
      break;
    }
  }
  if (version == 0 || (version == 2 && got < 540))
    throw InvalidInputError(at + ": not a NIfTI file (no NIfTI header size)");
  const bool magic_ok =
      version == 1 ? (std::memcmp(h + 344, "n+1", 4) == 0 || std::memcmp(h + 344, "ni1", 4) == 0)
                   : (std::memcmp(h + 4, "n+2", 4) == 0 || std::memcmp(h + 4, "ni2", 4) == 0);
  if (!magic_ok)
    throw InvalidInputError(at +
                            ": not a NIfTI file (no NIfTI magic; an Analyze 7.5 header holds no "
                            "orientation)");
  if (std::memcmp(h + (version == 1 ? 344 : 4), version == 1 ? "ni1" : "ni2", 4) == 0)
    throw InvalidInputError(at +
                            ": a header without its image (.hdr/.img pair); give a "
                            "single-file .nii or .nii.gz");
  const int datatype = version == 1 ? i16(70) : i16(12);
  const int bitpix = version == 1 ? i16(72) : i16(14);
  if (bits_of(datatype) == 0 || bits_of(datatype) != bitpix)
    throw InvalidInputError(at + ": datatype " + std::to_string(datatype) + " with " +
                            std::to_string(bitpix) + " bits per voxel is not a NIfTI datatype");
  std::int64_t dim[8];
  for (int d = 0; d < 8; ++d) dim[d] = version == 1 ? i16(40 + 2 * d) : i64(16 + 8 * d);
  if (dim[0] < 1 || dim[0] > 7)
    throw InvalidInputError(at + ": dim[0] = " + std::to_string(dim[0]) + " is not 1 to 7");
  for (int d = 1; d <= dim[0]; ++d)
    if (dim[d] < 1 || dim[d] > (std::int64_t{1} << 31))
      throw InvalidInputError(at + ": dim[" + std::to_string(d) + "] = " + std::to_string(dim[d]) +
                              " is not a size");
  const double offset =
      version == 1 ? static_cast<double>(field(108, float{})) : static_cast<double>(i64(168));
  if (!std::isfinite(offset) || offset < (version == 1 ? 348 : 540) || offset > 1e12)
    throw InvalidInputError(at + ": vox_offset " + std::to_string(offset) +
                            " does not lie after the header");
}

// Millimetres per spatial unit and milliseconds per time unit (xyzt_units).
double mm_per_unit(int xyzt_units) {
  switch (xyzt_units & 7) {
    case 1:
      return 1000.0;  // metre
    case 3:
      return 1e-3;  // micron
    default:
      return 1.0;  // mm, or unknown
  }
}
double ms_per_unit(int xyzt_units) {
  switch (xyzt_units & 56) {
    case 8:
      return 1000.0;  // second
    case 24:
      return 1e-3;  // microsecond
    default:
      return 1.0;  // millisecond, or unknown
  }
}

// The standard's voxel (i, j, k) to RAS transform: sform, else qform.
Matrix4d voxel_to_ras(vtkNIFTIImageHeader* h, const std::string& at) {
  Matrix4d m = Matrix4d::Identity();
  if (h->GetSFormCode() > 0) {
    double r[3][4];
    h->GetSRowX(r[0]);
    h->GetSRowY(r[1]);
    h->GetSRowZ(r[2]);
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 4; ++b) m(a, b) = r[a][b];
    return m;
  }
  if (h->GetQFormCode() > 0) {
    const double b = h->GetQuaternB(), c = h->GetQuaternC(), d = h->GetQuaternD();
    const double a2 = 1.0 - (b * b + c * c + d * d);
    // nifti1.h: a = sqrt(1 - b^2 - c^2 - d^2), 0 when rounding made it negative.
    const double a = a2 > 0 ? std::sqrt(a2) : 0.0;
    const Matrix3d rot = Eigen::Quaterniond(a, b, c, d).normalized().toRotationMatrix();
    const double qfac = h->GetPixDim(0) < 0 ? -1.0 : 1.0;
    const Vector3d scale(h->GetPixDim(1), h->GetPixDim(2), qfac * h->GetPixDim(3));
    m.topLeftCorner<3, 3>() = rot * scale.asDiagonal();
    m.block<3, 1>(0, 3) = Vector3d(h->GetQOffsetX(), h->GetQOffsetY(), h->GetQOffsetZ());
    return m;
  }
  throw InvalidInputError(at +
                          ": neither an sform nor a qform (sform_code and qform_code are 0): "
                          "the image's orientation in patient space is unknown");
}

// The file's size once decompressed. A truncated gzip stream reads as a
// shorter file without an error from VTK's reader: the stream is read to
// its end with zlib, whose checksum and length check catch it.
std::uintmax_t uncompressed_size(const fs::path& path, const std::string& at) {
  if (path.extension() != ".gz") return fs::file_size(path);
  gzFile f = gzopen(path.c_str(), "rb");
  if (!f) throw IoError(at + " cannot be opened");
  std::vector<char> buffer(1 << 16);
  std::uintmax_t total = 0;
  int n = 0;
  while ((n = gzread(f, buffer.data(), static_cast<unsigned>(buffer.size()))) > 0)
    total += static_cast<std::uintmax_t>(n);
  int code = Z_OK;
  const std::string message = n < 0 ? gzerror(f, &code) : "";
  // A stream cut short reads to its end without an error from gzread;
  // gzclose_r then reports that the trailer was never checked.
  const int closed = gzclose_r(f);
  if (n < 0 || closed != Z_OK)
    throw InvalidInputError(at + ": the gzip stream is truncated or corrupt" +
                            (message.empty() ? std::string() : " (" + message + ")"));
  return total;
}

// The voxels the header declares must be in the file before VTK allocates
// them: a corrupt header must not ask for gigabytes.
void check_declared_size(vtkNIFTIImageHeader* h, int dims, const fs::path& path,
                         const std::string& at) {
  std::uintmax_t voxels = 1;
  for (int d = 1; d <= std::max(dims, 3); ++d) {
    const auto n = static_cast<std::uintmax_t>(std::max<vtkTypeInt64>(1, h->GetDim(d)));
    if (voxels > (std::uintmax_t{1} << 40) / n)
      throw InvalidInputError(at + ": the header declares more than 2^40 voxels");
    voxels *= n;
  }
  const std::uintmax_t need =
      static_cast<std::uintmax_t>(std::max<vtkTypeInt64>(0, h->GetVoxOffset())) +
      voxels * static_cast<std::uintmax_t>(std::max(1, h->GetBitPix() / 8));
  const std::uintmax_t have = uncompressed_size(path, at);
  if (have < need)
    throw InvalidInputError(at + ": truncated: the header declares " + std::to_string(need) +
                            " bytes, the file holds " + std::to_string(have));
  if (voxels > kMaxLabelVoxels)
    throw InvalidInputError(at + ": " + std::to_string(voxels) + " voxels, more than the " +
                            std::to_string(kMaxLabelVoxels) + " a label map may hold");
}

// The image's values as integer labels in (i, j, k, t) order, rescaled by
// the header's slope and intercept; VTK orders slices so that (i, j, k) is
// right-handed: with qfac = -1 (`reversed`) its slice K is the file's slice
// nz - 1 - K.
void copy_labels(vtkDataArray& data, bool reversed, double slope, double inter,
                 const std::string& at, LabelVolume& v) {
  const bool rescale = slope != 0 && std::isfinite(slope) && (slope != 1 || inter != 0);
  v.labels.resize(static_cast<std::size_t>(v.size[0]) * static_cast<std::size_t>(v.size[1]) *
                  static_cast<std::size_t>(v.size[2]) * static_cast<std::size_t>(v.frames));
  const int nx = v.size[0], ny = v.size[1], nz = v.size[2];
  for (int K = 0; K < nz; ++K) {
    const int k = reversed ? nz - 1 - K : K;
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        const vtkIdType tuple = static_cast<vtkIdType>(i) +
                                static_cast<vtkIdType>(nx) *
                                    (static_cast<vtkIdType>(j) + static_cast<vtkIdType>(ny) * K);
        for (int t = 0; t < v.frames; ++t) {
          double value = data.GetComponent(tuple, t);
          if (rescale) value = value * slope + inter;
          if (!std::isfinite(value) || value != std::floor(value) ||
              std::abs(value) > std::numeric_limits<std::int32_t>::max()) {
            std::string what = std::isnan(value)   ? "NaN"
                               : std::isinf(value) ? "infinite"
                                                   : "not an integer";
            throw InvalidInputError(at + ": voxel (" + std::to_string(i) + ", " +
                                    std::to_string(j) + ", " + std::to_string(k) + ") of frame " +
                                    std::to_string(t) + " holds " + std::to_string(value) + " (" +
                                    what + "): a label map holds integer labels");
          }
          v.labels[v.index(i, j, k, t)] = static_cast<std::int32_t>(value);
        }
      }
  }
}

}  // namespace

LabelVolume read_nifti_label_volume(const fs::path& path) {
  const std::string at = "label map '" + path.string() + "'";
  if (!fs::exists(path)) throw IoError(at + " does not exist");
  if (fs::is_directory(path)) throw IoError(at + " is a folder, not a NIfTI file");
  check_raw_header(path, at);  // IoError when it cannot be opened
  VtkErrorCapture capture;
  vtkNew<vtkNIFTIImageReader> reader;
  if (!reader->CanReadFile(path.c_str()))
    throw InvalidInputError(at + ": not a NIfTI-1 or NIfTI-2 file (no valid header)");
  reader->SetFileName(path.c_str());
  reader->TimeAsVectorOn();
  reader->UpdateInformation();
  if (!capture.error().empty()) throw InvalidInputError(at + ": " + capture.error());
  vtkNIFTIImageHeader* h = reader->GetNIFTIHeader();
  const auto dims = static_cast<int>(h->GetDim(0));
  if (dims < 2 || dims > 4)
    throw InvalidInputError(at + ": " + std::to_string(dims) +
                            "-dimensional; a label map is 3D (one frame) or 4D (frames along "
                            "the 4th dimension)");
  if (h->GetDim(5) > 1)
    throw InvalidInputError(at + ": holds vectors (dim[5] = " + std::to_string(h->GetDim(5)) +
                            "), not one label per voxel");
  if (!real_scalar_datatype(h->GetDataType()))
    throw InvalidInputError(at + ": datatype " + std::to_string(h->GetDataType()) +
                            " (complex or RGB) cannot hold labels");
  LabelVolume v;
  for (int d = 0; d < 3; ++d)
    v.size[static_cast<std::size_t>(d)] = static_cast<int>(dims > d ? h->GetDim(d + 1) : 1);
  v.frames = dims == 4 ? static_cast<int>(h->GetDim(4)) : 1;
  if (v.size[0] < 1 || v.size[1] < 1 || v.size[2] < 1 || v.frames < 1)
    throw InvalidInputError(at + ": a dimension is empty");
  const double mm = mm_per_unit(h->GetXYZTUnits());
  Matrix4d ras = voxel_to_ras(h, at);
  ras.topRows<3>() *= mm;
  const Matrix4d ras_to_lps = Eigen::Vector4d(-1, -1, 1, 1).asDiagonal();
  v.voxel_to_patient = ras_to_lps * ras;
  if (dims == 4 && h->GetPixDim(4) > 0)
    v.frame_interval_ms = h->GetPixDim(4) * ms_per_unit(h->GetXYZTUnits());
  // A time step that is not a finite positive number is unknown (0), never
  // a NaN frame time (an infinite pixdim[4] gave frame 0 the time 0 x inf).
  if (!std::isfinite(v.frame_interval_ms) || v.frame_interval_ms < 0) v.frame_interval_ms = 0;

  check_declared_size(h, dims, path, at);
  reader->Update();
  if (!capture.error().empty()) throw InvalidInputError(at + ": " + capture.error());
  vtkImageData* image = reader->GetOutput();
  vtkDataArray* data = image ? image->GetPointData()->GetScalars() : nullptr;
  int ext[6] = {0, -1, 0, -1, 0, -1};
  if (image) image->GetExtent(ext);
  if (!data || ext[1] - ext[0] + 1 != v.size[0] || ext[3] - ext[2] + 1 != v.size[1] ||
      ext[5] - ext[4] + 1 != v.size[2] || data->GetNumberOfComponents() != v.frames)
    throw InvalidInputError(at + ": the voxel data does not match the header (a truncated file?)");
  copy_labels(*data, reader->GetQFac() < 0, h->GetSclSlope(), h->GetSclInter(), at, v);
  validate(v, path.string());
  return v;
}

ContourSet read_nifti_labels(const fs::path& path, const LabelMapping& mapping) {
  return trace_label_volume(read_nifti_label_volume(path), mapping, path.string());
}

void write_nifti_label_volume(const fs::path& path, const LabelVolume& v) {
  validate(v, path.string());
  if (!is_nifti_path(path))
    throw InvalidInputError("label map '" + path.string() +
                            "': the name must end in .nii or .nii.gz");
  const int nx = v.size[0], ny = v.size[1], nz = v.size[2];
  // VTK's image: spacing = the columns' lengths, a right-handed rotation;
  // a left-handed transform is stored with its slices reversed (qfac = -1).
  const Matrix4d ras = Eigen::Vector4d(-1, -1, 1, 1).asDiagonal() * v.voxel_to_patient;
  Matrix3d a = ras.topLeftCorner<3, 3>();
  const Vector3d spacing = a.colwise().norm();
  Matrix3d rot = a * spacing.cwiseInverse().asDiagonal();
  Vector3d offset = ras.block<3, 1>(0, 3);
  const bool left_handed = rot.determinant() < 0;
  if (left_handed) {
    offset += a.col(2) * (nz - 1);
    rot.col(2) *= -1;
  }
  vtkNew<vtkImageData> image;
  image->SetDimensions(nx, ny, nz);
  image->SetSpacing(spacing.x(), spacing.y(), spacing.z());
  vtkNew<vtkShortArray> data;
  data->SetNumberOfComponents(v.frames);
  data->SetNumberOfTuples(static_cast<vtkIdType>(nx) * ny * nz);
  for (int K = 0; K < nz; ++K) {
    const int k = left_handed ? nz - 1 - K : K;
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i)
        for (int t = 0; t < v.frames; ++t) {
          const std::int32_t label = v.at(i, j, k, t);
          if (label < std::numeric_limits<std::int16_t>::min() ||
              label > std::numeric_limits<std::int16_t>::max())
            throw InvalidInputError("label map '" + path.string() + "': label " +
                                    std::to_string(label) + " does not fit 16 bits");
          data->SetComponent(static_cast<vtkIdType>(i) +
                                 static_cast<vtkIdType>(nx) * (j + static_cast<vtkIdType>(ny) * K),
                             t, label);
        }
  }
  image->GetPointData()->SetScalars(data);
  vtkNew<vtkMatrix4x4> form;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) form->SetElement(r, c, rot(r, c));
    form->SetElement(r, 3, offset(r));
  }
  // A temporary beside the target with the same NIfTI extension (VTK picks
  // the format and the compression by it), renamed when complete.
  static std::atomic<unsigned long> counter{0};
  const std::string name = path.filename().string();
  const std::string ext =
      name.size() > 7 && name.substr(name.size() - 7) == ".nii.gz" ? ".nii.gz" : ".nii";
  std::string tmp_name = ".";
  tmp_name.append(name, 0, name.size() - ext.size());
  tmp_name.append(".tmp-").append(std::to_string(::getpid())).append("-");
  tmp_name.append(std::to_string(counter++)).append(ext);
  const fs::path tmp = path.parent_path() / tmp_name;
  std::error_code ec;
  if (!path.parent_path().empty()) fs::create_directories(path.parent_path(), ec);
  VtkErrorCapture capture;
  vtkNew<vtkNIFTIImageWriter> writer;
  writer->SetInputData(image);
  writer->SetFileName(tmp.c_str());
  writer->SetQFac(left_handed ? -1.0 : 1.0);
  writer->SetQFormMatrix(form);
  writer->SetSFormMatrix(form);
  if (v.frames > 1) {
    writer->SetTimeDimension(v.frames);
    writer->SetTimeSpacing(v.frame_interval_ms > 0 ? v.frame_interval_ms : 1.0);
  }
  writer->SetDescription("rvbench label map");
  vtkNew<vtkNIFTIImageHeader> header;
  header->SetXYZTUnits(2 | 16);  // NIFTI_UNITS_MM | NIFTI_UNITS_MSEC
  writer->SetNIFTIHeader(header);
  writer->Write();
  if (!capture.error().empty() || !fs::exists(tmp)) {
    fs::remove(tmp, ec);
    throw IoError("cannot write label map '" + path.string() + "': " + capture.error());
  }
  fs::rename(tmp, path, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw IoError("cannot write label map '" + path.string() + "': " + ec.message());
  }
}

}  // namespace rvbench::recon
