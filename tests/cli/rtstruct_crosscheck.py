#!/usr/bin/python3
"""RT Structure Sets against a second, independent implementation: pydicom.

1. `rvbench phantom --format rtstruct` (an oblique stack, non-square
   pixels, two frames): pydicom reads the structure set and its images; every
   contour must reference an image of the series whose geometry is the
   contour JSON's slice's, hold that slice's points through equation (1),
   and the images' trigger times must be the frames'.
2. pydicom writes structure sets: ROI names in another case, several ROIs,
   a POINT contour, no images, and with images of its own; `rvbench
   convert` must give the slices and points; broken ones (a contour off its
   image's plane, a non-planar contour, an ROI without contours, a missing
   ROI, a reference to an absent image) must fail with exit 2 and a message
   naming the file and the problem.

Usage: rtstruct_crosscheck.py RVBENCH WORKDIR
"""
import json
import subprocess
import sys

try:
    import numpy as np
    import pydicom
    from pydicom.dataset import Dataset, FileMetaDataset
    from pydicom.sequence import Sequence
    from pydicom.uid import ExplicitVRLittleEndian, generate_uid
except ImportError as e:  # the test needs Debian's python3-pydicom
    sys.exit(f"FAIL: {e} (install python3-pydicom: bootstrap.sh does)")

rvbench, work = sys.argv[1], sys.argv[2]
RTSTRUCT, MR = "1.2.840.10008.5.1.4.1.1.481.3", "1.2.840.10008.5.1.4.1.1.4"
failures = []


def check(cond, what):
    if not cond:
        failures.append(what)
        print("FAIL:", what)


def run(*args, rc=0):
    r = subprocess.run([rvbench, *args], capture_output=True, text=True)
    if r.returncode != rc:
        failures.append(f"rvbench {' '.join(args)}: exit {r.returncode}, expected {rc}: {r.stderr.strip()[:300]}")
        print("FAIL:", failures[-1])
    return r


def patient(slice_, ij):
    """Equation (1): P = S + X PixelSpacing[1] i + Y PixelSpacing[0] j."""
    s = np.array(slice_["image_position_patient"])
    o = slice_["image_orientation_patient"]
    x, y = np.array(o[:3]), np.array(o[3:])
    ps = slice_["pixel_spacing"]
    ij = np.asarray(ij)
    return s + np.outer(ij[:, 0] * ps[1], x) + np.outer(ij[:, 1] * ps[0], y)


# --- 1. rvbench writes, pydicom reads ----------------------------------------
spec = {"family": "crescent-rv", "motion": {"frames": 2},
        "acquisition": {"stack_tilt_deg": 20, "pixel_spacing_mm": [1.6, 1.3], "rows": 160, "columns": 176}}
json.dump(spec, open(f"{work}/spec.json", "w"))
run("phantom", "--spec", f"{work}/spec.json", "--out", f"{work}/rt", "--format", "rtstruct", "--no-meshes")
run("phantom", "--spec", f"{work}/spec.json", "--out", f"{work}/json", "--no-meshes")
contours = json.load(open(f"{work}/json/contours.json"))
rs = pydicom.dcmread(f"{work}/rt/rtstruct.dcm")
check(rs.SOPClassUID == RTSTRUCT and rs.Modality == "RTSTRUCT", "SOP class / modality")
check([r.ROIName for r in rs.StructureSetROISequence] == ["RV"], "ROI names")
images = {}
import glob
for f in sorted(glob.glob(f"{work}/rt/images/*.dcm")):
    im = pydicom.dcmread(f)
    check(im.SOPClassUID == MR and im.Rows == 160 and im.Columns == 176, f"{f}: class or matrix")
    check(len(im.PixelData) == 160 * 176 * 2, f"{f}: pixel data size")
    images[im.SOPInstanceUID] = im
expected = [(fr, s) for fr in contours["frames"] for s in fr["slices"]]
check(len(images) == len(expected), f"{len(images)} images for {len(expected)} slices")
by_uid = {}
seq = rs.ROIContourSequence[0].ContourSequence
check(rs.ROIContourSequence[0].ReferencedROINumber == rs.StructureSetROISequence[0].ROINumber, "ROI numbers")
n_contours = sum(len(s["contours"]) for _, s in expected)
check(len(seq) == n_contours, f"{len(seq)} contours, JSON holds {n_contours}")
# Match each JSON contour to its image by geometry, then compare points.
for fr, s in expected:
    ipp = np.array(s["image_position_patient"])
    match = [u for u, im in images.items()
             if np.allclose(np.array(im.ImagePositionPatient, float), ipp, atol=1e-6)
             and abs(float(im.TriggerTime) - fr.get("time_ms", fr["index"])) < 1e-3]
    check(len(match) == 1, f"frame {fr['index']} slice {s['id']}: {len(match)} images match")
    if len(match) != 1:
        continue
    im = images[match[0]]
    check(np.allclose(np.array(im.ImageOrientationPatient, float), s["image_orientation_patient"], atol=1e-9)
          and np.allclose(np.array(im.PixelSpacing, float), s["pixel_spacing"], atol=1e-12),
          f"frame {fr['index']} slice {s['id']}: image geometry")
    mine = [c for c in seq if c.ContourImageSequence[0].ReferencedSOPInstanceUID == match[0]]
    check(len(mine) == len(s["contours"]), f"frame {fr['index']} slice {s['id']}: {len(mine)} contours")
    for c, jc in zip(mine, s["contours"]):
        pts = np.array(c.ContourData, float).reshape(-1, 3)
        check(c.ContourGeometricType == "CLOSED_PLANAR" and int(c.NumberOfContourPoints) == len(pts),
              "contour type and count")
        want = patient(s, jc["points_px"])
        check(pts.shape == want.shape and np.abs(pts - want).max() < 1e-6,
              f"frame {fr['index']} slice {s['id']}: points differ by {np.abs(pts - want).max() if pts.shape == want.shape else 'shape'}")

# --- 2. pydicom writes, rvbench reads ----------------------------------------
rot = np.array([[0.36, 0.48, -0.8], [-0.8, 0.6, 0.0], [0.48, 0.64, 0.6]])  # columns X, Y, normal
X, Y, N = rot[:, 0], rot[:, 1], rot[:, 2]
origin = np.array([-40.0, 25.0, 12.0])


def square(k, half, centre=(0.0, 0.0), off=0.0):
    """A square of half-width `half` on plane k (10 mm apart), in patient space."""
    cx, cy = centre
    corners = [(-half, -half), (half, -half), (half, half), (-half, half)]
    return [origin + N * (10.0 * k + off) + X * (cx + u) + Y * (cy + v) for u, v in corners]


def file_meta(sop_class, uid):
    m = FileMetaDataset()
    m.MediaStorageSOPClassUID = sop_class
    m.MediaStorageSOPInstanceUID = uid
    m.TransferSyntaxUID = ExplicitVRLittleEndian
    return m


def save(ds, path):
    ds.is_little_endian, ds.is_implicit_VR = True, False
    ds.save_as(path, write_like_original=False)


def write_images(folder, planes=3):
    import os
    os.makedirs(folder, exist_ok=True)
    uids = []
    for k in range(planes):
        uid = generate_uid()
        d = Dataset()
        d.file_meta = file_meta(MR, uid)
        d.SOPClassUID, d.SOPInstanceUID, d.Modality = MR, uid, "MR"
        d.ImagePositionPatient = [float(v) for v in origin + N * 10.0 * k]
        d.ImageOrientationPatient = [float(v) for v in np.r_[X, Y]]
        d.PixelSpacing = [1.25, 0.75]
        d.SliceThickness = 10
        d.Rows, d.Columns, d.SamplesPerPixel, d.BitsAllocated = 8, 8, 1, 16
        d.BitsStored, d.HighBit, d.PixelRepresentation = 16, 15, 0
        d.PhotometricInterpretation = "MONOCHROME2"
        d.PixelData = bytes(128)
        save(d, f"{folder}/im{k}.dcm")
        uids.append(uid)
    return uids


def write_rtstruct(path, rois, image_uids=None):
    """rois: [(name, [(points, image index or None, type)])]."""
    uid = generate_uid()
    ds = Dataset()
    ds.file_meta = file_meta(RTSTRUCT, uid)
    ds.SOPClassUID, ds.SOPInstanceUID, ds.Modality = RTSTRUCT, uid, "RTSTRUCT"
    ds.StructureSetLabel = "pydicom"
    ds.StructureSetROISequence, ds.ROIContourSequence = Sequence(), Sequence()
    for n, (name, cs) in enumerate(rois, start=1):
        r = Dataset()
        r.ROINumber, r.ROIName = n, name
        ds.StructureSetROISequence.append(r)
        rc = Dataset()
        rc.ReferencedROINumber = n
        rc.ContourSequence = Sequence()
        for pts, image, kind in cs:
            c = Dataset()
            c.ContourGeometricType = kind
            c.NumberOfContourPoints = len(pts)
            c.ContourData = [round(float(v), 6) for p in pts for v in p]
            if image is not None:
                ci = Dataset()
                ci.ReferencedSOPClassUID, ci.ReferencedSOPInstanceUID = MR, image_uids[image]
                c.ContourImageSequence = Sequence([ci])
            rc.ContourSequence.append(c)
        ds.ROIContourSequence.append(rc)
    save(ds, path)


# Without images: the planes become slices; a POINT contour is skipped.
rv = [(square(k, 20 - 3 * k), None, "CLOSED_PLANAR") for k in range(3)]
rv.append(([origin + N * 10.0], None, "POINT"))
lv = [(square(k, 8, centre=(30, 0)), None, "CLOSED_PLANAR") for k in range(3)]
write_rtstruct(f"{work}/pd.dcm", [("RV Endo", rv), ("LV Endocardium", lv)])
r = run("convert", f"{work}/pd.dcm", "--roi", "RV= rv endo ,LV=lv ENDOCARDIUM", "--out", f"{work}/pd.json")
if r.returncode == 0:
    got = json.load(open(f"{work}/pd.json"))
    check(len(got["frames"]) == 1 and len(got["frames"][0]["slices"]) == 3, "pydicom set: 1 frame, 3 slices")
    check("1 POINT contour(s) skipped" in got["metadata"].get("reader_notes", ""), "POINT noted")
    for k, s in enumerate(sorted(got["frames"][0]["slices"], key=lambda s: np.dot(N, s["image_position_patient"]))):
        names = sorted(c["structure"] for c in s["contours"])
        check(names == ["LV", "RV"], f"slice {k}: structures {names}")
        c = next(c for c in s["contours"] if c["structure"] == "RV")
        back = patient(s, c["points_px"])
        check(np.abs(back - np.array(square(k, 20 - 3 * k))).max() < 1e-5, f"slice {k}: RV points")

# With images: geometry from them; a contour off its image's plane fails.
uids = write_images(f"{work}/pd-images")
write_rtstruct(f"{work}/pd-img.dcm", [("RV", [(square(k, 15), k, "CLOSED_PLANAR") for k in range(3)])], uids)
r = run("convert", f"{work}/pd-img.dcm", "--roi", "RV=RV", "--images", f"{work}/pd-images", "--out", f"{work}/pd-img.json")
if r.returncode == 0:
    got = json.load(open(f"{work}/pd-img.json"))
    ss = got["frames"][0]["slices"]
    check(len(ss) == 3 and all(len(s["contours"]) == 1 for s in ss), "pydicom set with images: 3 slices")
    for s in ss:
        check(s["pixel_spacing"] == [1.25, 0.75], f"spacing {s['pixel_spacing']}")
bad = {
    "off-plane.dcm": ([("RV", [(square(k, 15, off=(2.0 if k == 1 else 0)), k, "CLOSED_PLANAR") for k in range(3)])], uids, True, "off its referenced image's plane"),
    "not-planar.dcm": ([("RV", [(square(0, 15)[:3] + [square(0, 15)[3] + N * 3], None, "CLOSED_PLANAR")])], None, False, "off the contour's plane"),
    "empty-roi.dcm": ([("RV", [])], None, False, "has no closed planar contours"),
    "missing-roi.dcm": ([("Right ventricle", rv[:3]), ("LV", lv)], None, False, "ROIs present: 'Right ventricle', 'LV'"),
    "absent-image.dcm": ([("RV", [(square(k, 15), k, "CLOSED_PLANAR") for k in range(3)])], [generate_uid()] * 3, True, "does not hold"),
}
for name, (rois, refs, with_images, text) in bad.items():
    write_rtstruct(f"{work}/{name}", rois, refs)
    args = ["convert", f"{work}/{name}", "--roi", "RV=RV", "--out", f"{work}/{name}.json"]
    if with_images:
        args += ["--images", f"{work}/pd-images"]
    r = run(*args, rc=2)
    check(text in r.stderr and name in r.stderr, f"{name}: message {r.stderr.strip()[:200]!r} lacks {text!r}")
    check(not __import__("os").path.exists(f"{work}/{name}.json"), f"{name}: output written")

print("rtstruct cross-check:", "ok" if not failures else f"{len(failures)} failures")
sys.exit(1 if failures else 0)
