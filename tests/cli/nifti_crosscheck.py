#!/usr/bin/python3
"""NIfTI label maps against a second, independent implementation: nibabel.

1. `rvbench phantom --format nifti` on an oblique stack with non-square
   pixels: nibabel reads the file, and its affine, flipped from RAS to LPS,
   must give every slice's DICOM geometry of the same phantom's contour JSON
   (ImagePositionPatient, orientation, PixelSpacing [rows, columns]), with
   int16 labels {0, 1}, units mm / ms and the frame interval of the truth.
2. nibabel writes label maps (left-handed sform + qform, float32 labels;
   qform only; sform only): `rvbench convert` must give, per slice k,
   the geometry of nibabel's affine and a contour of area w h - 1/2 pixels
   around each w x h block of labels (the 0.5 iso-line's corners).

Usage: nifti_crosscheck.py RVBENCH WORKDIR
"""
import json
import math
import subprocess
import sys

try:
    import nibabel as nib
    import numpy as np
except ImportError as e:  # the test needs Debian's python3-nibabel
    sys.exit(f"FAIL: {e} (install python3-nibabel: bootstrap.sh does)")

rvbench, work = sys.argv[1], sys.argv[2]
LPS = np.diag([-1.0, -1.0, 1.0])
failures = []


def check(cond, what):
    if not cond:
        failures.append(what)
        print("FAIL:", what)


def run(*args):
    r = subprocess.run([rvbench, *args], capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"FAIL: rvbench {' '.join(args)}: exit {r.returncode}: {r.stderr.strip()}")
    return r.stdout


def geometry_of_affine(affine, k):
    """DICOM geometry of slice k from a RAS voxel-to-world affine."""
    a = LPS @ affine[:3, :3]
    ipp = LPS @ (affine[:3, :3] @ [0, 0, k] + affine[:3, 3])
    x, y = a[:, 0], a[:, 1]
    return ipp, x / np.linalg.norm(x), y / np.linalg.norm(y), [np.linalg.norm(y), np.linalg.norm(x)]


def close(a, b, tol):
    return np.allclose(np.asarray(a, float), np.asarray(b, float), atol=tol, rtol=0)


# --- 1. rvbench writes, nibabel reads ---------------------------------------
spec = {"family": "crescent-rv", "motion": {"frames": 3},
        "acquisition": {"stack_tilt_deg": 20, "pixel_spacing_mm": [1.6, 1.3], "slice_thickness_mm": 9}}
json.dump(spec, open(f"{work}/spec.json", "w"))
run("phantom", "--spec", f"{work}/spec.json", "--out", f"{work}/nii", "--format", "nifti", "--no-meshes")
run("phantom", "--spec", f"{work}/spec.json", "--out", f"{work}/json", "--no-meshes")
img = nib.load(f"{work}/nii/labels.nii.gz")
contours = json.load(open(f"{work}/json/contours.json"))
truth = json.load(open(f"{work}/json/truth.json"))
slices = contours["frames"][0]["slices"]
check(img.shape[2] == len(slices) and img.shape[3] == 3, f"shape {img.shape}, {len(slices)} slices")
check(img.get_data_dtype() == np.int16, f"dtype {img.get_data_dtype()}")
check(img.header.get_xyzt_units() == ("mm", "msec"), f"units {img.header.get_xyzt_units()}")
interval = truth["frames"][1]["time_ms"] - truth["frames"][0]["time_ms"]
check(abs(float(img.header["pixdim"][4]) - interval) < 1e-3, f"pixdim[4] {img.header['pixdim'][4]} vs {interval}")
# The qform's quaternion is stored in float32 and its a = sqrt(1 - b^2 - c^2
# - d^2) loses digits near a 180 degree rotation (this stack's): 0.01 mm.
check(close(img.get_sform(), img.get_qform(), 1e-2), "sform and qform differ")
data = np.asanyarray(img.dataobj)
check(set(np.unique(data)) <= {0, 1} and all(data[..., t].sum() > 0 for t in range(3)), "labels")
oblique = False
for k, s in enumerate(slices):
    ipp, x, y, spacing = geometry_of_affine(img.affine, k)
    iop = s["image_orientation_patient"]
    oblique = oblique or any(0.01 < abs(v) < 0.99 for v in iop)
    check(close(ipp, s["image_position_patient"], 1e-3), f"slice {k}: position {ipp} vs {s['image_position_patient']}")
    check(close(x, iop[:3], 1e-5) and close(y, iop[3:], 1e-5), f"slice {k}: orientation {x} {y} vs {iop}")
    check(close(spacing, s["pixel_spacing"], 1e-5), f"slice {k}: spacing {spacing} vs {s['pixel_spacing']}")
check(oblique, "the phantom's stack is not oblique: the check would not see a RAS/LPS error")

# --- 2. nibabel writes, rvbench reads -----------------------------------------
blocks = [(3, 12, 5, 11), (4, 9, 6, 10), (6, 8, 7, 8)]  # (i0, i1, j0, j1) per slice


def label_volume(dtype):
    d = np.zeros((20, 16, 3), dtype=dtype)
    for k, (i0, i1, j0, j1) in enumerate(blocks):
        d[i0:i1 + 1, j0:j1 + 1, k] = 1
    return d


rot = np.array([[0.36, 0.48, -0.8], [-0.8, 0.6, 0.0], [0.48, 0.64, 0.6]])  # orthonormal, det +1
cases = {
    # left-handed (det < 0): nibabel stores qfac = -1 in the qform.
    "left-handed.nii.gz": (np.c_[rot @ np.diag([1.25, 1.75, -8.0]), [10, -20, 35]], np.float32, "both"),
    "qform-only.nii": (np.c_[rot @ np.diag([1.5, 1.5, 10.0]), [-5, 7, 2]], np.int16, "qform"),
    "sform-only.nii.gz": (np.c_[rot.T @ np.diag([0.9, 1.1, 6.0]), [1, 2, 3]], np.uint8, "sform"),
}
for name, (affine34, dtype, forms) in cases.items():
    affine = np.vstack([affine34, [0, 0, 0, 1]])
    img = nib.Nifti1Image(label_volume(dtype), affine)
    img.header.set_xyzt_units("mm", "msec")
    if forms == "qform":
        img.set_sform(None, code=0)
        img.set_qform(affine, code=1)
    elif forms == "sform":
        img.set_qform(None, code=0)
        img.set_sform(affine, code=1)
    nib.save(img, f"{work}/{name}")
    out = f"{work}/{name}.json"
    run("convert", f"{work}/{name}", "--labels", "RV=1", "--out", out)
    got = json.load(open(out))["frames"][0]["slices"]
    check(len(got) == 3, f"{name}: {len(got)} slices")
    for k, s in enumerate(got):
        ipp, x, y, spacing = geometry_of_affine(affine, k)
        iop = s["image_orientation_patient"]
        check(close(ipp, s["image_position_patient"], 1e-3), f"{name} slice {k}: position {s['image_position_patient']} vs {ipp}")
        check(close(x, iop[:3], 1e-5) and close(y, iop[3:], 1e-5), f"{name} slice {k}: orientation {iop} vs {x} {y}")
        check(close(spacing, s["pixel_spacing"], 1e-5), f"{name} slice {k}: spacing {s['pixel_spacing']} vs {spacing}")
        i0, i1, j0, j1 = blocks[k]
        check(len(s["contours"]) == 1, f"{name} slice {k}: {len(s['contours'])} contours")
        p = np.array(s["contours"][0]["points_px"])
        area = 0.5 * abs(np.dot(p[:, 0], np.roll(p[:, 1], -1)) - np.dot(p[:, 1], np.roll(p[:, 0], -1)))
        want = (i1 - i0 + 1) * (j1 - j0 + 1) - 0.5
        check(abs(area - want) < 1e-4, f"{name} slice {k}: contour area {area} px, expected {want}")
        # The contour lies around the block: its pixel bounding box.
        check(close(p.min(axis=0), [i0 - 0.5, j0 - 0.5], 1e-6) and close(p.max(axis=0), [i1 + 0.5, j1 + 0.5], 1e-6),
              f"{name} slice {k}: contour box {p.min(axis=0)} {p.max(axis=0)}")

print("nifti cross-check:", "ok" if not failures else f"{len(failures)} failures")
sys.exit(1 if failures else 0)
