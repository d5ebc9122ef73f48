#!/usr/bin/python3
"""Writes the malformed-input corpus (files + cases.tsv) in this folder.

Run by hand after changing it, with Debian's python3 (its RT structure
sets are written with python3-pydicom); its output is committed, CI only
reads the files (tests/cli/malformed_inputs.sh). Each case: the command kind, the
input, the exit code expected and a text the message must contain."""
import json, copy, os, math
import pathlib
ROOT = str(pathlib.Path(__file__).resolve().parents[2])
root = ROOT + "/tests/malformed"
base = json.load(open(ROOT + "/recon/examples/two-slices.json"))
cases = []  # (kind, path, rc, substring)
def cj(name, obj=None, text=None, rc=2, sub=""):
    p = f"contours/{name}.json"
    os.makedirs(f"{root}/contours", exist_ok=True)
    with open(f"{root}/{p}", "w") as f:
        f.write(text if text is not None else json.dumps(obj, indent=1, allow_nan=True))
    cases.append(("recon", p, rc, sub))
def mod(fn):
    o = copy.deepcopy(base); fn(o); return o
full = json.dumps(base, indent=1)
compact = json.dumps(base)
cj("truncated", text=full[: len(full) // 2], sub="JSON")
cj("empty-file", text="", sub="JSON")
cj("not-an-object", text="[1,2,3]", sub="object")
cj("wrong-format", mod(lambda o: o.update(format="something-else")), sub="format")
cj("future-version", mod(lambda o: o.update(version=99)), sub="version")
cj("version-as-string", mod(lambda o: o.update(version="1")), sub="version")
cj("frames-not-array", mod(lambda o: o.update(frames={"a": 1})), sub="frames")
cj("no-frames", mod(lambda o: o.update(frames=[])), sub="frame")
cj("index-as-string", mod(lambda o: o["frames"][0].update(index="zero")), sub="index")
cj("duplicate-frame-index", mod(lambda o: o["frames"].append(copy.deepcopy(o["frames"][0]))), sub="frame")
cj("unknown-view", mod(lambda o: o["frames"][0]["slices"][0].update(view="SIDE")), sub="slice 'sax-00': view must be")
cj("duplicate-slice-id", mod(lambda o: o["frames"][0]["slices"][1].update(id="sax-00")), sub="sax-00")
cj("points-wrong-type", mod(lambda o: o["frames"][0]["slices"][0]["contours"][0].update(points_px="many")), sub="points_px")
cj("point-with-three-coords", mod(lambda o: o["frames"][0]["slices"][0]["contours"][0]["points_px"].__setitem__(1, [1, 2, 3])), sub="points_px")
cj("nan-coordinate", text=compact.replace("[100, 60]", "[NaN, 60]", 1), sub="JSON")
cj("nan-as-string", mod(lambda o: o["frames"][0]["slices"][0]["contours"][0]["points_px"].__setitem__(1, ["NaN", 60])), sub="points_px")
cj("inf-coordinate", text=compact.replace("[100, 60]", "[1e999, 60]", 1), sub="JSON")
cj("huge-coordinate", text=compact.replace("[100, 60]", "[1e300, 60]", 1), sub="1e6 pixels")
cj("far-position", mod(lambda o: o["frames"][0]["slices"][0].update(image_position_patient=[1e200, 0, 0])), sub="ImagePositionPatient")
cj("negative-pixel-spacing", mod(lambda o: o["frames"][0]["slices"][0].update(pixel_spacing=[-1.5, 1.25])), sub="PixelSpacing")
cj("zero-pixel-spacing", mod(lambda o: o["frames"][0]["slices"][0].update(pixel_spacing=[0, 0])), sub="PixelSpacing")
cj("huge-pixel-spacing", mod(lambda o: o["frames"][0]["slices"][0].update(pixel_spacing=[1e300, 1e300])), sub="PixelSpacing")
cj("non-unit-orientation", mod(lambda o: o["frames"][0]["slices"][0].update(image_orientation_patient=[2, 0, 0, 0, 1, 0])), sub="unit")
cj("parallel-orientation", mod(lambda o: o["frames"][0]["slices"][0].update(image_orientation_patient=[1, 0, 0, 1, 0, 0])), sub="parallel")
cj("non-orthogonal-orientation", mod(lambda o: o["frames"][0]["slices"][0].update(image_orientation_patient=[1, 0, 0, 0.5, math.sqrt(0.75), 0])), sub="orthogonal")
cj("orientation-five-values", mod(lambda o: o["frames"][0]["slices"][0].update(image_orientation_patient=[1, 0, 0, 0, 1])), sub="image_orientation_patient")
cj("two-points", mod(lambda o: o["frames"][0]["slices"][0]["contours"][0].update(points_px=[[1, 1], [5, 5]])), sub="3 points")
cj("duplicate-points-only", mod(lambda o: o["frames"][0]["slices"][0]["contours"][0].update(points_px=[[7, 7]] * 50)), sub="distinct")
cj("collinear-points", mod(lambda o: o["frames"][0]["slices"][0]["contours"][0].update(points_px=[[0, 0], [5, 5], [10, 10], [20, 20]])), sub="area")
cj("unknown-field", mod(lambda o: o["frames"][0]["slices"][0].update(pixel_spcing=[1, 1])), sub="pixel_spcing")
cj("huge-index", mod(lambda o: o["frames"][0].update(index=10**30)), sub="index")
cj("negative-thickness", mod(lambda o: o["frames"][0]["slices"][0].update(slice_thickness_mm=-8)), sub="thickness")
# Inconsistent geometry: both slices of the stack in one plane with different contours.
cj("coplanar-slices", mod(lambda o: o["frames"][0]["slices"][1].update(image_position_patient=[-100.0, -100.0, 0.0], slice_location_mm=0.0)), sub="plane")
# A figure-eight (self-intersecting) contour: repaired by the documented rule, with a warning naming it.
cj("self-intersecting-contour", mod(lambda o: o["frames"][0]["slices"][0]["contours"][0].update(points_px=[[60, 60], [100, 100], [100, 60], [60, 100]])), rc=0, sub="self-intersect")
# An open polyline on a short-axis slice (only long-axis contours may be open), and a mistyped flag.
cj("open-short-axis-contour", mod(lambda o: o["frames"][0]["slices"][0]["contours"][0].update(closed=False)), sub="open contour on a short-axis slice")
cj("closed-not-boolean", mod(lambda o: o["frames"][0]["slices"][0]["contours"][0].update(closed="no")), sub="'closed' must be true or false")
# Landmarks: a mistyped point, and a valve point far from every contour
# (reconstructed, the point named in a warning and not used).
cj("landmark-point-mistyped", mod(lambda o: o["frames"][0]["slices"][0].update(landmarks=[{"name": "TRICUSPID_VALVE", "point_px": "here"}])), sub="landmark 0")
cj("landmarks-not-array", mod(lambda o: o["frames"][0]["slices"][0].update(landmarks={"name": "x"})), sub="landmarks")
cj("valve-point-far-away", mod(lambda o: o["frames"][0]["slices"][0].update(landmarks=[{"name": "TRICUSPID_VALVE", "point_px": [5000, 5000]}])), rc=0, sub="landmark TRICUSPID_VALVE")
# Deeply nested arrays (parser recursion).
cj("deep-nesting", text='{"format":"rvbench-contours","version":1,"frames":' + "[" * 100000 + "]" * 100000 + "}", sub="JSON")

# biv-me folders
def bv(name, gp, si, rc=2, sub=""):
    d = f"bivme/{name}"
    os.makedirs(f"{root}/{d}", exist_ok=True)
    if gp is not None:
        open(f"{root}/{d}/GPFile_000.txt", "w").write(gp)
    if si is not None:
        open(f"{root}/{d}/SliceInfoFile.txt", "w").write(si)
    cases.append(("recon", d, rc, sub))
hdr = "x\ty\tz\tcontour type\tframeID\tweight\ttime frame\n"
def ring(z, sid, r=20.0, n=24, typ=("SAX_RV_FREEWALL", "SAX_RV_SEPTUM")):
    lines = []
    for k in range(n):
        t = 2 * math.pi * k / n
        typ_k = typ[0] if k < n // 2 else typ[1]
        lines.append(f"{r*math.cos(t):.5f}\t{r*math.sin(t):.5f}\t{z:.5f}\t{typ_k}\t{sid}\t1.0\t0")
    return "\n".join(lines) + "\n"
def si_line(sid, z, iop="1 0 0 0 1 0", ps="1.5 1.5"):
    return f"uid-{sid}.dcm\tsliceID: \t{sid}\tImagePositionPatient\t-100\t-100\t{z}\tImageOrientationPatient\t" + "\t".join(iop.split()) + "\tPixelSpacing\t" + "\t".join(ps.split()) + "\n"
good_gp = hdr + ring(0, 1) + ring(8, 2) + ring(16, 3, 15)
good_si = si_line(1, 0) + si_line(2, 8) + si_line(3, 16)
bv("truncated-gpfile", good_gp[: len(good_gp) // 2 - 17], good_si, sub="GPFile_000.txt")
bv("missing-sliceinfo", good_gp, None, rc=3, sub="SliceInfoFile.txt")
bv("missing-gpfiles", None, good_si, sub="GPFile")
bv("nan-coordinate", good_gp.replace("20.00000", "nan", 1), good_si, sub="finite")
bv("inf-coordinate", good_gp.replace("20.00000", "inf", 1), good_si, sub="finite")
bv("text-in-number", good_gp.replace("20.00000", "twenty", 1), good_si, sub="twenty")
bv("unknown-slice", good_gp + "1\t2\t3\tSAX_RV_FREEWALL\t77\t1.0\t0\n", good_si, sub="77")
bv("sliceinfo-missing-orientation", good_gp, good_si.replace("ImageOrientationPatient", "Orientation"), sub="ImageOrientationPatient")
bv("sliceinfo-non-unit-orientation", good_gp, si_line(1, 0, "3 0 0 0 1 0") + si_line(2, 8) + si_line(3, 16), sub="unit")
bv("sliceinfo-duplicate-slice", good_gp, good_si + si_line(2, 8), sub="twice")
bv("sliceinfo-empty", good_gp, "", sub="no slices")
bv("point-off-plane", good_gp.replace("\t0.00000\tSAX_RV_FREEWALL\t1", "\t5.00000\tSAX_RV_FREEWALL\t1", 1), good_si, sub="slice plane")
bv("huge-slice-id", hdr + ring(0, 1).replace("\t1\t1.0\t0\n", "\t1e30\t1.0\t0\n") + ring(8, 2), good_si, sub="slice id")
bv("fractional-slice-id", good_gp.replace("\t2\t1.0\t0\n", "\t2.5\t1.0\t0\n", 1), good_si, sub="slice id")
bv("only-lv-contours", hdr + ring(0, 1, typ=("SAX_LV_ENDOCARDIAL", "SAX_LV_ENDOCARDIAL")), good_si, sub="RV")
bv("short-line", good_gp + "1\t2\t3\n", good_si, sub="expected")

# study files
def st(name, obj=None, text=None, sub=""):
    p = f"studies/{name}.json"
    os.makedirs(f"{root}/studies", exist_ok=True)
    open(f"{root}/{p}", "w").write(text if text is not None else json.dumps(obj, indent=1))
    cases.append(("study", p, 2, sub))
# Files of another rvbench format say what they are.
cj("truth-file", {"format": "rvbench-truth", "version": 1, "ed_frame": 0, "es_frame": 4}, sub="is a phantom truth file (format")
st("contours-file", base, sub="is a contour file (format")
# A small valid study, each case below breaks one thing of it.
gate = json.loads(r"""{"format": "rvbench-study", "version": 1, "name": "gate", "description": "Small enough for CI: ellipsoid, truncated ellipsoid and crescent RV at 8 mm, exact contours, ED and ES of one subject; accuracy, surface distance, validity, quality and time of the graph cut, beside disc summation.", "seed": 1, "cohort": {"kind": "subjects", "subjects": [{"id": "gate", "sex": "F", "edv_ml": 150, "esv_ml": 60}]}, "phantom": {"motion": {"frames": 10}}, "variants": [{"name": "ellipsoid", "phantom": {"family": "ellipsoid"}}, {"name": "truncated", "phantom": {"family": "truncated-ellipsoid"}}, {"name": "crescent", "phantom": {"family": "crescent-rv"}}], "methods": [{"name": "graph-cut", "kind": "graph-cut"}, {"name": "disc-summation", "kind": "disc-summation"}], "reference": "truth", "frames": "ed-es", "surface_frames": "ed-es"}""")
def smod(fn):
    o = copy.deepcopy(gate); fn(o); return o
st("truncated", text=json.dumps(gate)[:40], sub="JSON")
st("unknown-method", smod(lambda o: o["methods"].append({"name": "x", "kind": "marching-cubes"})), sub="marching-cubes")
st("unknown-key", smod(lambda o: o.update(metrcs=["volume_error"])), sub="metrcs")
st("unknown-family", smod(lambda o: o.update(variants=[{"name": "v", "phantom": {"family": "banana"}}])), sub="banana")
st("future-version", smod(lambda o: o.update(version=42)), sub="version")
st("seed-as-string", smod(lambda o: o.update(seed="abc")), sub="seed")
st("bad-frames", smod(lambda o: o.update(frames="some")), sub="frames")
st("reference-not-a-method", smod(lambda o: o.update(reference="commercial")), sub="commercial")
st("negative-slice-spacing", smod(lambda o: o.update(phantom={"motion": {"frames": 10}, "acquisition": {"slice_thickness_mm": -8}})), sub="thickness")
st("huge-raster", smod(lambda o: o.update(phantom={"motion": {"frames": 10}, "acquisition": {"rows": 10**9, "columns": 10**9, "mode": "rasterised"}})), sub="rows")
st("huge-slice-count", smod(lambda o: o.update(phantom={"motion": {"frames": 10}, "acquisition": {"slice_count": 2000000000}})), sub="slice")
st("huge-frame-count", smod(lambda o: o.update(phantom={"motion": {"frames": 10**9}})), sub="frames")
st("huge-cohort", smod(lambda o: o.update(cohort={"kind": "draw", "n": 10**12})), sub="n")
# Found by fuzz_study: kind "subjects" without its list escaped as a raw JSON exception.
st("cohort-subjects-missing", smod(lambda o: o.update(cohort={"kind": "subjects"})), sub="subjects")
st("subject-sex-empty", smod(lambda o: o.update(cohort={"kind": "subjects", "subjects": [{"id": "a", "sex": ""}]})), sub="sex")
st("input-not-a-string", {"format": "rvbench-study", "version": 1, "name": "r", "inputs": [3], "methods": [{"name": "disc", "kind": "disc-summation"}], "reference": "disc"}, sub="must hold paths")
st("method-params-typo", smod(lambda o: o["methods"][0].update(params={"alpah": 1})), sub="alpah")
# External methods: a command that is not a list of strings, an output that is a path,
# an unknown input format, a timeout of zero.
st("external-command-string", smod(lambda o: o["methods"].append({"name": "x", "kind": "external", "command": "python3 x.py"})), sub="'command' must be")
st("external-output-path", smod(lambda o: o["methods"].append({"name": "x", "kind": "external", "command": ["true"], "output": "../mesh.vtp"})), sub="file name in the case folder")
st("external-input-format", smod(lambda o: o["methods"].append({"name": "x", "kind": "external", "command": ["true"], "input_format": "dicom"})), sub="dicom")
st("external-timeout-zero", smod(lambda o: o["methods"].append({"name": "x", "kind": "external", "command": ["true"], "timeout_s": 0})), sub="timeout_s")
st("shape-based-params", smod(lambda o: o["methods"].append({"name": "x", "kind": "shape-based", "params": {"end_extension_slices": 5}})), sub="end_extension_slices")
st("long-axis-typo", smod(lambda o: o.update(phantom={"motion": {"frames": 10}, "long_axis": {"angle": [0]}})), sub="angle")
st("unreachable-input", {"format": "rvbench-study", "version": 1, "name": "r", "inputs": ["/nonexistent/folder"], "methods": [{"name": "disc", "kind": "disc-summation"}], "reference": "disc"}, sub="/nonexistent/folder")

# meshes (rvbench measure)
def me(name, text, rc=2, sub=""):
    p = f"meshes/{name}"
    os.makedirs(f"{root}/meshes", exist_ok=True)
    open(f"{root}/{p}", "w").write(text)
    cases.append(("measure", p, rc, sub))
me("empty.off", "OFF\n0 0 0\n", sub="empty")
me("face-index-out-of-range.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n", sub="out of range")
me("nan-vertex.off", "OFF\n4 4 0\n0 0 0\n1 0 0\nnan 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 1 2 3\n3 0 3 2\n", sub="not a valid OFF")
me("truncated.vtp", '<?xml version="1.0"?>\n<VTKFile type="PolyData" version="1.0">\n<PolyData>\n<Piece NumberOfPoints="4" NumberOfPolys="4">\n<Points>\n<DataArray type="Float32" NumberOfComponents="3" format="ascii">\n0 0 0 1 0', sub="truncated.vtp")
me("not-a-mesh.stl", "this is not an STL file\n", sub="not-a-mesh.stl")
me("huge-counts.off", "OFF\n2000000000 2000000000 0\n0 0 0\n", sub="more than the file")
me("truncated.ply", "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n", sub="more than the file")
me("truncated-body.ply", "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\nelement face 2\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 1\n", sub="not a valid PLY")
me("face-index-out-of-range.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n", sub="out of range")
# A PLY file's bytes named .stl: read as binary STL its header "declares"
# two billion triangles (VTK's reader allocated past 2 GB for it).
p = "meshes/ply-bytes.stl"
open(f"{root}/{p}", "wb").write(open(ROOT + "/tests/fuzz/seeds/mesh/tetra-binary.ply", "rb").read())
cases.append(("measure", p, 2, "more than the file's"))
me("vertices-only.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n", sub="no faces")

# NIfTI-1 label maps (recon with --labels RV=1), written byte by byte here
# (struct, gzip), independently of the reader's library.
import struct, gzip
def nifti_bytes(dims=(4, 20, 20, 3, 1, 1, 1, 1), datatype=4, values=None, sform=None,
                qform_code=0, sform_code=1, pixdim=(1.0, 1.5, 1.5, 8.0, 1, 1, 1, 1), magic=b"n+1\0"):
    """A single-file NIfTI-1 (.nii): the 348-byte header, 4 extension bytes, the data."""
    fmt = {2: "B", 4: "h", 16: "f", 64: "d", 128: "B"}[datatype]
    bitpix = {2: 8, 4: 16, 16: 32, 64: 64, 128: 24}[datatype]
    h = bytearray(348)
    struct.pack_into("<i", h, 0, 348)
    struct.pack_into("<8h", h, 40, *dims)
    struct.pack_into("<hh", h, 70, datatype, bitpix)
    struct.pack_into("<8f", h, 76, *pixdim)
    struct.pack_into("<f", h, 108, 352.0)      # vox_offset
    struct.pack_into("<f", h, 112, 1.0)        # scl_slope
    struct.pack_into("<B", h, 123, 2 | 16)     # mm, ms
    struct.pack_into("<hh", h, 252, qform_code, sform_code)
    rows = sform if sform is not None else [[-1.5, 0, 0, 10], [0, -1.5, 0, 20], [0, 0, 8, -30]]
    for r, row in enumerate(rows):
        struct.pack_into("<4f", h, 280 + 16 * r, *row)
    h[344:348] = magic
    n = 1
    for d in dims[1 : dims[0] + 1]: n *= d
    if datatype == 128: n *= 3
    if values is None:
        values = [0] * n
        for k in range(dims[3] if dims[0] >= 3 else 1):  # a 6 x 5 block labelled 1 in each slice
            for j in range(5, 10):
                for i in range(4, 10):
                    values[i + dims[1] * (j + dims[2] * k)] = 1
    return bytes(h) + b"\0\0\0\0" + struct.pack(f"<{len(values)}{fmt}", *values)
def nf(name, data, sub, gz=False):
    p = f"nifti/{name}"
    os.makedirs(f"{root}/nifti", exist_ok=True)
    with open(f"{root}/{p}", "wb") as f:
        f.write(gzip.compress(data, mtime=0) if gz else data)
    cases.append(("recon-labels", p, 2, sub))
good = nifti_bytes()
def with_value(datatype, v):
    vals = list(struct.unpack("<1200h", good[352:]))
    vals[3] = v
    return nifti_bytes(datatype=datatype, values=vals)
nf("nan-label.nii", with_value(16, float("nan")), "NaN")
nf("float-label.nii", with_value(16, 1.5), "not an integer")
nf("five-dimensions.nii", nifti_bytes(dims=(5, 20, 20, 3, 1, 1, 1, 1)), "5-dimensional")
nf("vector-voxels.nii", nifti_bytes(dims=(5, 20, 20, 3, 1, 2, 1, 1)), "5-dimensional")
nf("rgb.nii", nifti_bytes(datatype=128), "RGB")
nf("no-orientation.nii", nifti_bytes(sform_code=0), "orientation")
nf("singular-sform.nii", nifti_bytes(sform=[[-1.5, 0, 0, 10], [0, -1.5, 0, 20], [0, 0, 0, -30]]), "singular")
nf("sheared-sform.nii", nifti_bytes(sform=[[-1.5, 0.5, 0, 10], [0, -1.5, 0, 20], [0, 0, 8, -30]]), "shears")
nf("no-rv-label.nii", nifti_bytes(values=[2 if v else 0 for v in struct.unpack("<1200h", good[352:])]), "labels present: 0, 2")
nf("truncated.nii", good[: len(good) - 1000], "truncated")
gzipped = gzip.compress(good, mtime=0)
nf("truncated.nii.gz", gzipped[: len(gzipped) - 30], "truncated", gz=False)
nf("huge-dimensions.nii", nifti_bytes(dims=(4, 32000, 32000, 32000, 32000, 1, 1, 1), values=[0] * 16), "2^40 voxels")
nf("huge-but-short.nii", nifti_bytes(dims=(3, 4000, 4000, 200, 1, 1, 1, 1), values=[0] * 16), "truncated")
# Found by fuzz_nifti: VTK's reader read out of bounds on an unknown datatype.
nf("unknown-datatype.nii", good[:70] + struct.pack("<hh", 11051, 1024) + good[74:], "not a NIfTI datatype")
nf("not-nifti.nii", b"this is not a NIfTI file\n" * 20, "not a NIfTI")
nf("bad-magic.nii", nifti_bytes(magic=b"xyz\0"), "not a NIfTI")

# DICOM RT structure sets (recon with --roi RV=RV), written with pydicom.
import pydicom
from pydicom.dataset import Dataset, FileMetaDataset
from pydicom.sequence import Sequence
from pydicom.uid import ExplicitVRLittleEndian
pydicom.config.settings.writing_validation_mode = pydicom.config.IGNORE
RTSTRUCT_UID, MR_UID = "1.2.840.10008.5.1.4.1.1.481.3", "1.2.840.10008.5.1.4.1.1.4"
def square(k, half=10.0, tilt=0.0):
    return [(-half, -half, 8.0 * k), (half, -half, 8.0 * k + tilt), (half, half, 8.0 * k + tilt), (-half, half, 8.0 * k)]
def rtstruct_bytes(rois, sop_class=RTSTRUCT_UID, count_fix=0, refs=None):
    ds = Dataset()
    ds.file_meta = FileMetaDataset()
    ds.file_meta.MediaStorageSOPClassUID = sop_class
    ds.file_meta.MediaStorageSOPInstanceUID = "1.2.3.4"
    ds.file_meta.TransferSyntaxUID = ExplicitVRLittleEndian
    ds.SOPClassUID, ds.SOPInstanceUID = sop_class, "1.2.3.4"
    ds.Modality = "RTSTRUCT" if sop_class == RTSTRUCT_UID else "MR"
    ds.StructureSetROISequence, ds.ROIContourSequence = Sequence(), Sequence()
    for n, (name, contours) in enumerate(rois, start=1):
        r = Dataset(); r.ROINumber, r.ROIName = n, name
        ds.StructureSetROISequence.append(r)
        rc = Dataset(); rc.ReferencedROINumber = n; rc.ContourSequence = Sequence()
        for pts in contours:
            c = Dataset()
            c.ContourGeometricType = "CLOSED_PLANAR"
            c.NumberOfContourPoints = len(pts) + count_fix
            c.ContourData = [str(v) for p in pts for v in p]
            if refs is not None:
                ci = Dataset()
                ci.ReferencedSOPClassUID, ci.ReferencedSOPInstanceUID = MR_UID, refs[len(rc.ContourSequence)]
                c.ContourImageSequence = Sequence([ci])
            rc.ContourSequence.append(c)
        ds.ROIContourSequence.append(rc)
    ds.is_little_endian, ds.is_implicit_VR = True, False
    import io
    buf = io.BytesIO()
    ds.save_as(buf, write_like_original=False)
    return buf.getvalue()
def rt(name, data, sub):
    p = f"rtstruct/{name}"
    os.makedirs(f"{root}/rtstruct", exist_ok=True)
    open(f"{root}/{p}", "wb").write(data)
    cases.append(("recon-rois", p, 2, sub))
good_rt = rtstruct_bytes([("RV", [square(k) for k in range(3)])])
rt("not-dicom.dcm", b"not a DICOM file\n" * 30, "not a readable DICOM")
rt("mr-image.dcm", rtstruct_bytes([("RV", [square(0)])], sop_class=MR_UID), "not an RT Structure Set")
rt("missing-roi.dcm", rtstruct_bytes([("Right ventricle", [square(k) for k in range(3)])]), "ROIs present: 'Right ventricle'")
rt("empty-roi.dcm", rtstruct_bytes([("RV", [])]), "no closed planar contours")
rt("point-count.dcm", rtstruct_bytes([("RV", [square(k) for k in range(3)])], count_fix=1), "values for 5 points")
rt("nan-point.dcm", rtstruct_bytes([("RV", [square(0), [(float("nan"), 0, 8)] + square(1)[1:], square(2)])]), "finite")
rt("two-points.dcm", rtstruct_bytes([("RV", [square(0), square(1)[:2], square(2)])]), "fewer than 3 points")
rt("not-planar.dcm", rtstruct_bytes([("RV", [square(0), square(1)[:3] + [(-10.0, 10.0, 14.0)], square(2)])]), "off the contour's plane")
rt("not-parallel.dcm", rtstruct_bytes([("RV", [square(0), square(1, tilt=4.0), square(2)])]), "not parallel")
rt("truncated.dcm", good_rt[: len(good_rt) // 2], "rtstruct/truncated.dcm")
# With an image folder (rtstruct-images/images, three axial MR images 8 mm
# apart): a contour off its image's plane, a reference to an absent image.
import io
os.makedirs(f"{root}/rtstruct-images/images", exist_ok=True)
image_uids = []
for k in range(3):
    d = Dataset()
    d.file_meta = FileMetaDataset()
    d.file_meta.MediaStorageSOPClassUID, d.file_meta.MediaStorageSOPInstanceUID = MR_UID, f"1.2.3.5.{k}"
    d.file_meta.TransferSyntaxUID = ExplicitVRLittleEndian
    d.SOPClassUID, d.SOPInstanceUID, d.Modality = MR_UID, f"1.2.3.5.{k}", "MR"
    d.ImagePositionPatient, d.ImageOrientationPatient = [-20, -20, 8.0 * k], [1, 0, 0, 0, 1, 0]
    d.PixelSpacing = [1.5, 1.5]
    d.is_little_endian, d.is_implicit_VR = True, False
    d.save_as(f"{root}/rtstruct-images/images/im{k}.dcm", write_like_original=False)
    image_uids.append(f"1.2.3.5.{k}")
def rti(name, data, sub):
    p = f"rtstruct-images/{name}"
    open(f"{root}/{p}", "wb").write(data)
    cases.append(("recon-rois-images", p, 2, sub))
rti("off-plane.dcm", rtstruct_bytes([("RV", [square(0), [(x, y, z + 3.0) for x, y, z in square(1)], square(2)])], refs=image_uids), "off its referenced image's plane")
rti("absent-image.dcm", rtstruct_bytes([("RV", [square(k) for k in range(3)])], refs=image_uids[:2] + ["1.2.3.5.99"]), "does not hold")
os.makedirs(f"{ROOT}/tests/fuzz/seeds/rtstruct", exist_ok=True)
open(f"{ROOT}/tests/fuzz/seeds/rtstruct/three-squares.dcm", "wb").write(good_rt)

# A valid label map: the NIfTI fuzz target's seed.
os.makedirs(f"{ROOT}/tests/fuzz/seeds/nifti", exist_ok=True)
open(f"{ROOT}/tests/fuzz/seeds/nifti/blocks.nii", "wb").write(good)

with open(f"{root}/cases.tsv", "w") as f:
    f.write("# kind\tpath (relative to tests/malformed)\texpected exit code\texpected text in the message (case-insensitive)\n")
    for c in cases:
        f.write("\t".join(map(str, c)) + "\n")
print(len(cases))
