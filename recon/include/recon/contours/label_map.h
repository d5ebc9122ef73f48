#pragma once
// Segmentation label maps: a volume of integer labels (one per structure, 0
// background), as segmentation networks and the public benchmarks write
// them, and the tracing of its labels into the contour model.
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "rvbench/contours.h"
#include "rvbench/label_volume.h"

namespace rvbench::recon {

/// Which labels make each structure: a structure is the union of its labels.
struct LabelMapping {
  std::vector<std::pair<std::string, std::vector<std::int32_t>>> structures;
};

/// A named convention or an explicit list:
///  - "acdc": ACDC (Bernard et al., IEEE TMI 37(11), 2018): 1 RV cavity,
///    2 myocardium, 3 LV cavity -> RV=1, LV=3, LV_EPI=2+3;
///  - "mnms": M&Ms and M&Ms-2 (Campello et al., IEEE TMI 40(12), 2021):
///    1 LV cavity, 2 myocardium, 3 RV cavity -> RV=3, LV=1, LV_EPI=1+2;
///  - "NAME=L[+L...],...", e.g. "RV=1,LV=3" or "RV=1,LV_EPI=2+3".
/// Throws InvalidInputError naming the text for an unknown preset, a
/// malformed entry, a label that is not an integer, or a repeated name.
LabelMapping parse_label_mapping(const std::string& text);

/// "RV=1,LV=3,LV_EPI=2+3" (the explicit form of a mapping).
std::string to_string(const LabelMapping& mapping);

/// The label map as contours, frame t -> Frame t (time t x frame interval),
/// slice k -> Slice "sax-KK" (view SAX) with the DICOM geometry of the
/// voxel-to-patient map. Per slice and structure the region of voxels with
/// one of its labels is traced at the 0.5 iso-line of its mask (VTK's
/// flying edges in 2D): midway between the centres of voxels in and out, so
/// a region's area is its voxel count's less an eighth of a pixel at each
/// convex corner of its pixel outline and more at each concave one. Each
/// connected region is one contour (diagonal neighbours are joined as VTK's
/// case table has it); holes in a region (papillary muscles left out of a
/// cavity) are filled, noted in metadata["reader_notes"], as are structures
/// no voxel carries. A volume that carries none of the mapping's labels is an
/// error naming the labels it holds. metadata["label_mapping"] records the
/// mapping, metadata["label_volumes_ml"] (JSON text: {"RV": [mL per
/// frame], ...}) each structure's voxel count times
/// the voxel volume (|det| of the voxel-to-patient map's 3 x 3 part: pixel
/// area times slice spacing, ACDC's evaluation), one value per frame.
ContourSet trace_label_volume(const LabelVolume& volume, const LabelMapping& mapping,
                              const std::string& source);

}  // namespace rvbench::recon
