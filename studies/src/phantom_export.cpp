#include "studies/phantom_export.h"

#include "recon/contours/nifti_io.h"
#include "recon/contours/rtstruct_io.h"
#include "rvbench/errors.h"

namespace rvbench::studies {
namespace fs = std::filesystem;

namespace {

// The series as a label map (label 1 = the phantom's structure): every
// frame's truth shape rasterised over the planned slices' slabs.
void write_label_map(const phantoms::PhantomSeries& series,
                     const phantoms::AcquisitionParams& acquisition, const fs::path& path) {
  const auto ed = phantoms::shape_from_json(series.truth.ed_shape);
  std::vector<std::unique_ptr<phantoms::Shape>> shapes;
  std::vector<const phantoms::Shape*> frames;
  for (const auto& f : series.truth.frames) {
    shapes.push_back(series.truth.frame_shape(f.index, *ed));
    frames.push_back(shapes.back().get());
  }
  std::vector<SliceGeometry> stack;
  for (const auto& s : series.contours.frames.at(0).slices)
    if (s.view == SliceView::ShortAxis) stack.push_back(s.geometry);
  LabelVolume volume = phantoms::acquire_label_volume(frames, stack, acquisition, 1);
  if (series.truth.frames.size() > 1)
    volume.frame_interval_ms = series.truth.frames[1].time_ms - series.truth.frames[0].time_ms;
  recon::write_nifti_label_volume(path, volume);
}

}  // namespace

PhantomFormat phantom_format_from_string(const std::string& text, const std::string& where) {
  if (text == "json" || text == "contours") return PhantomFormat::Contours;
  if (text == "nifti") return PhantomFormat::Nifti;
  if (text == "rtstruct") return PhantomFormat::Rtstruct;
  throw InvalidInputError(where + ": '" + text +
                          "' is not a phantom format (json, nifti or rtstruct)");
}

fs::path write_phantom_input(const phantoms::PhantomSeries& series,
                             const phantoms::AcquisitionParams& acquisition, PhantomFormat format,
                             const fs::path& out) {
  fs::create_directories(out);
  switch (format) {
    case PhantomFormat::Nifti:
      write_label_map(series, acquisition, out / "labels.nii.gz");
      return out / "labels.nii.gz";
    case PhantomFormat::Rtstruct: {
      recon::RtstructWriteParams p;
      p.rows = acquisition.rows;
      p.columns = acquisition.columns;
      p.patient_id = series.truth.subject.id.empty() ? "rvbench-phantom" : series.truth.subject.id;
      recon::write_rtstruct(out / "rtstruct.dcm", out / "images", series.contours, p);
      return out / "rtstruct.dcm";
    }
    case PhantomFormat::Contours:
      break;
  }
  recon::write_contours_json(out / "contours.json", series.contours);
  return out / "contours.json";
}

recon::InputOptions phantom_input_options(PhantomFormat format,
                                          const phantoms::AcquisitionParams& acquisition,
                                          const fs::path& out) {
  recon::InputOptions o;
  if (format == PhantomFormat::Nifti) o.labels = acquisition.structure + "=1";
  if (format == PhantomFormat::Rtstruct) {
    o.rois = acquisition.structure + "=" + acquisition.structure;
    o.images = (out / "images").string();
  }
  return o;
}

}  // namespace rvbench::studies
