#!/usr/bin/env python3
"""Writes the bad-input corpus of eval/tests/bad_inputs.rs (run from this folder).

Each file is one malformed or hostile input of a class issue 22 names (memory, NaN/inf, bad
values, messages); cases.toml says which command reads it and what its one-line error must
name. The files are checked in; this script only regenerates them. Files named fuzz_* are
inputs the fuzz targets found (fuzz/), kept as they were found, and are not written here."""
import os, struct, zlib

def w(path, data):
    os.makedirs(os.path.dirname(path) or ".", exist_ok=True)
    mode = "wb" if isinstance(data, bytes) else "w"
    with open(path, mode) as f:
        f.write(data)

# ---- images: a small good pair, then bad PFMs ----
W, H = 32, 24
def pfm(values, w=W, h=H, scale=b"-1"):
    return b"Pf\n%d %d\n%s\n" % (w, h, scale) + b"".join(struct.pack("<f", v) for v in values)
def ramp(shift=0):
    return [100.0 + ((c + shift) * 7 % 31) + 3 * (r % 5) for r in range(H) for c in range(W)]
w("good/left.pfm", pfm(ramp(0)))
w("good/right.pfm", pfm(ramp(2)))
def with_pixel(k, v):
    x = ramp(0); x[k] = v; return pfm(x)
w("pfm/nan_pixel.pfm", with_pixel(5 + 2 * W, float("nan")))
w("pfm/inf_pixel.pfm", with_pixel(7, float("inf")))
w("pfm/minus_inf_pixel.pfm", with_pixel(W * H - 1, float("-inf")))
w("pfm/all_nan.pfm", pfm([float("nan")] * (W * H)))
w("pfm/huge_header.pfm", b"Pf\n100000 100000\n-1\n" + b"\0" * 64)
w("pfm/truncated_data.pfm", pfm(ramp(0))[:-10])
w("pfm/bad_magic.pfm", b"PF\n2 2\n-1\n" + b"\0" * 48)
w("pfm/negative_width.pfm", b"Pf\n-3 2\n-1\n" + b"\0" * 24)
w("pfm/zero_height.pfm", b"Pf\n3 0\n-1\n")
w("pfm/bad_scale.pfm", b"Pf\n2 2\nabc\n" + b"\0" * 16)
w("pfm/truncated_header.pfm", b"Pf\n2")

# ---- PNG ----
def chunk(kind, body):
    return struct.pack(">I", len(body)) + kind + body + struct.pack(">I", zlib.crc32(kind + body) & 0xFFFFFFFF)
sig = b"\x89PNG\r\n\x1a\n"
w("png/huge_dimensions.png", sig + chunk(b"IHDR", struct.pack(">IIBBBBB", 100000, 100000, 8, 0, 0, 0, 0)) + chunk(b"IDAT", zlib.compress(b"\0" * 64)) + chunk(b"IEND", b""))
raw = b"".join(b"\0" + bytes([(r * 9 + c) % 256 for c in range(8)]) for r in range(6))
good_png = sig + chunk(b"IHDR", struct.pack(">IIBBBBB", 8, 6, 8, 0, 0, 0, 0)) + chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b"")
w("png/truncated.png", good_png[: len(good_png) // 2])
w("png/not_a_png.png", "this is text, not an image\n")
w("png/empty.png", b"")

# ---- PLY ----
HDR = "ply\nformat ascii 1.0\ncomment origin 0 0 0\nelement vertex %d\nproperty float x\nproperty float y\nproperty float z\nproperty float intensity\nend_header\n"
pts = [(1.0 + 0.01 * k, -0.5 + 0.005 * k, 0.2 + 0.01 * k, 0.5) for k in range(100)]
def ascii_ply(ps, count=None):
    return HDR % (len(ps) if count is None else count) + "".join("%s %s %s %s\n" % p for p in ps)
w("good/cloud.ply", ascii_ply(pts))
w("good/curve.csv", "distance_m,intensity\n0.5,0.2\n5.0,0.05\n")
w("ply/nan_x.ply", ascii_ply(pts[:10] + [("nan", 0, 1, 0.5)] + pts[10:]))
w("ply/inf_intensity.ply", ascii_ply(pts[:20] + [(1, 0, 1, "inf")] + pts[20:]))
BH = "ply\nformat binary_little_endian 1.0\nelement vertex %d\nproperty float x\nproperty float y\nproperty float z\nproperty float intensity\nproperty double time\nend_header\n"
def bin_ply(ps, count=None):
    body = b"".join(struct.pack("<ffffd", *p) for p in ps)
    return (BH % (len(ps) if count is None else count)).encode() + body
bpts = [(1.0 + 0.01 * k, 0.0, 0.5, 0.4, 0.001 * k) for k in range(50)]
w("ply/binary_nan_z.ply", bin_ply(bpts[:3] + [(1.0, 0.0, float("nan"), 0.4, 0.0)] + bpts[3:]))
w("ply/binary_inf_time.ply", bin_ply(bpts[:7] + [(1.0, 0.0, 0.5, 0.4, float("inf"))] + bpts[7:]))
w("ply/claims_1e9_ascii.ply", ascii_ply(pts, count=1000000000))
w("ply/claims_1e9_binary.ply", bin_ply(bpts, count=1000000000))
w("ply/body_longer_ascii.ply", ascii_ply(pts, count=60))
w("ply/body_longer_binary.ply", bin_ply(bpts, count=40))
w("ply/no_intensity.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\nend_header\n1 2 3\n")
w("ply/list_property.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty list uchar int idx\nend_header\n1 2\n")
w("ply/unknown_type.ply", "ply\nformat binary_little_endian 1.0\nelement vertex 1\nproperty float128 x\nend_header\n" + "\0" * 16)
w("ply/big_endian.ply", "ply\nformat binary_big_endian 1.0\nelement vertex 1\nproperty float x\nend_header\n\0\0\0\0")
w("ply/no_end_header.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n1\n")
w("ply/far_away.ply", ascii_ply([(1e30, 1e30, 1e30, 0.5)] * 20))

# ---- separation curves ----
w("curve/nan_intensity.csv", "distance_m,intensity\n1.0,0.5\n2.0,nan\n")
w("curve/negative_distance.csv", "distance_m,intensity\n-1.0,0.5\n")
w("curve/decreasing.csv", "distance_m,intensity\n2.0,0.5\n1.0,0.4\n")
w("curve/bad_header.csv", "d,i\n1.0,0.5\n")

# ---- poses ----
PH = "t_s,x_m,y_m,z_m,qw,qx,qy,qz\n"
w("poses/nan_position.csv", PH + "0,0,0,0,1,0,0,0\n1,nan,0,0,1,0,0,0\n")
w("poses/bad_header.csv", "t,x,y,z\n0,0,0,0\n")

# ---- voxels of score ----
VH = "level,ix,iy,iz,x,y,z,size,occupied,free,state\n"
w("voxels/nan_mass.csv", VH + "0,1,1,1,0.5,0.5,0.5,0.1,nan,0.2,occupied\n")
w("voxels/bad_header.csv", "a,b,c\n1,2,3\n")

# ---- scenarios ----
SCENE = open("scene.toml.in").read()
def scene(name, old, new):
    assert old in SCENE, old
    w("scenario/" + name, SCENE.replace(old, new, 1))
scene("nan_temperature.toml", "ambient_temperature_c = 20.0", "ambient_temperature_c = nan")
scene("inf_in_array.toml", "size_m = [0.2, 4.0, 4.0]", "size_m = [0.2, inf, 4.0]")
scene("minus_inf_inline.toml", "look_at_m = [1.0, 0.0, 0.0]", "look_at_m = [1.0, 0.0, 0.0]\nlens = { blur_px = -inf }")
scene("nan_emissivity.toml", "emissivity = 0.9", "emissivity = nan")
scene("unclosed_array.toml", "size_m = [0.2, 4.0, 4.0]", "size_m = [0.2, 4.0, 4.0")
scene("unclosed_table.toml", "[smoke]", "[smoke")
scene("negative_size.toml", "size_m = [0.2, 4.0, 4.0]", "size_m = [0.2, -4.0, 4.0]")
scene("unknown_shape.toml", 'shape = "cuboid"', 'shape = "teapot"')
scene("unknown_key.toml", "albedo = 0.5", "albedo = 0.5\nalbedoo = 0.5")
scene("huge_camera.toml", "width = 33\nheight = 25", "width = 100000\nheight = 100000")
scene("unknown_material.toml", 'material = "m"', 'material = "steel"')
w("scenario/empty.toml", "")
w("scenario/huge_radius.toml", SCENE + '\n[[objects]]\nname = "ball"\nmaterial = "m"\nshape = "ball"\nradius_m = 1e39\ncenter_m = [5.0, 0.0, 0.0]\n')
def timeline_scene(name, csv):
    w("scenario/" + name + ".csv", csv)
    scene(name + ".toml", "concentration_mg_m3 = 100.0", 'visibility_timeline = "%s.csv"' % name)
timeline_scene("timeline_negative", "t_s,visibility_m\n0,1000\n60,-5\n")
timeline_scene("timeline_nan", "t_s,visibility_m\n0,1000\n60,nan\n")
timeline_scene("timeline_decreasing", "t_s,visibility_m\n0,1000\n-60,5\n")
timeline_scene("timeline_no_header", "0,1000\n60,5\n")
def grid_scene(name, csv):
    w("scenario/" + name + ".csv", csv)
    scene(name + ".toml", 'field = "uniform-layer"\nconcentration_mg_m3 = 100.0\nregion_min_m = [-10.0, -10.0, -10.0]\nregion_max_m = [10.0, 10.0, 10.0]',
          'field = "grid"\norigin_m = [0.0, -1.0, -1.0]\nvoxel_size_m = [0.5, 0.5, 0.5]\ndims = [4, 4, 4]\nfile = "%s.csv"' % name)
GH = "ix,iy,iz,mass_concentration_mg_m3,temperature_c\n"
grid_scene("grid_out_of_range", GH + "0,0,0,100,50\n9,0,0,100,50\n")
grid_scene("grid_nan", GH + "0,0,0,nan,50\n")
grid_scene("grid_bad_header", "i,j,k,m,t\n0,0,0,1,2\n")

# ---- experiment configurations ----
CH4 = open("../../../scenarios/data/experiments/ch4.toml").read()
def config(name, old, new):
    assert old in CH4, old
    w("config/" + name, CH4.replace(old, new, 1))
import re
m = re.search(r"^frames = \d+$", CH4, re.M)
config("nan_value.toml", "truth_max_range_m = 12.0", "truth_max_range_m = nan")
config("unknown_key.toml", m.group(0), m.group(0) + "\nframez = 3")
config("wrong_type.toml", m.group(0), 'frames = "many"')
config("negative_frames.toml", m.group(0), "frames = -3")

