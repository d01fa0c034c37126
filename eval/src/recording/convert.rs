//! smokebench's data as ROS 2 messages and back: LIDAR and stereo clouds and voxel maps as
//! `PointCloud2`, images as `Image`, camera models as `CameraInfo`, poses as transforms.

use super::ros2::{
    CameraInfo, FLOAT32, Header, Image, PointCloud2, PointField, Quaternion, RegionOfInterest, RosBytes,
    Transform, TransformStamped, UINT8, UINT16, UINT32, Vector3, datatype_size,
};
use crate::EvalError;
use crate::sensors_file::CameraEntry;
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion};
use pipeline::fusion::{EvidenceMap, FusionSpace, StateMap, VoxelState};
use pipeline::stereo::{StereoCloud, StereoPoint};
use pipeline::{LidarPoint, PointCloud, ReturnLabel};

/// Largest point count of a cloud read from a recording (the PLY reader's bound).
pub const MAX_POINTS: usize = 50_000_000;

/// The layout of a point with its fields one after the other (no alignment padding: ROS
/// readers take each field at its offset).
fn packed(spec: &[(&str, u8)]) -> (Vec<PointField>, u32) {
    let mut offset = 0u32;
    let fields = spec
        .iter()
        .map(|(name, datatype)| {
            let f = PointField {
                name: (*name).into(),
                offset,
                datatype: *datatype,
                count: 1,
            };
            offset += datatype_size(*datatype) as u32;
            f
        })
        .collect();
    (fields, offset)
}

/// An unordered cloud of `n` points of `fields`/`step`, filled point by point by `put`.
fn cloud_message(
    header: Header,
    (fields, step): (Vec<PointField>, u32),
    n: usize,
    mut put: impl FnMut(usize, &mut PointWriter),
) -> PointCloud2 {
    let mut data = vec![0u8; n * step as usize];
    let offsets: Vec<usize> = fields.iter().map(|f| f.offset as usize).collect();
    for (k, chunk) in data.chunks_exact_mut(step as usize).enumerate() {
        put(
            k,
            &mut PointWriter {
                bytes: chunk,
                offsets: &offsets,
            },
        );
    }
    PointCloud2 {
        header,
        height: 1,
        width: n as u32,
        fields,
        is_bigendian: false,
        point_step: step,
        row_step: n as u32 * step,
        data: RosBytes(data),
        is_dense: true,
    }
}

/// Writes one point's fields by their index in the layout.
struct PointWriter<'a> {
    bytes: &'a mut [u8],
    offsets: &'a [usize],
}

impl PointWriter<'_> {
    fn put(&mut self, field: usize, value: &[u8]) {
        let o = self.offsets[field];
        self.bytes[o..o + value.len()].copy_from_slice(value);
    }
    fn f32(&mut self, field: usize, v: f32) {
        self.put(field, &v.to_le_bytes());
    }
}

/// A LIDAR cloud as `PointCloud2` in the sensor's frame `frame_id`: fields `x y z intensity`
/// (float32), `echo` (uint8), `ring` (uint16, the scan layer, when `beams_per_layer` is given:
/// devices with layers) and, with `with_time`, `time` (float32, the beam's time after the
/// stamp, s: what a moving platform's deskewing needs). Points are packed without padding.
/// `sensor_from_cloud` maps the cloud's points into the sensor frame.
pub fn lidar_cloud(
    cloud: &PointCloud,
    sensor_from_cloud: &Isometry3<f64>,
    stamp_s: f64,
    frame_id: &str,
    beams_per_layer: Option<usize>,
    with_time: bool,
) -> PointCloud2 {
    let mut spec = vec![
        ("x", FLOAT32),
        ("y", FLOAT32),
        ("z", FLOAT32),
        ("intensity", FLOAT32),
    ];
    if with_time {
        spec.push(("time", FLOAT32));
    }
    spec.push(("echo", UINT8));
    if beams_per_layer.is_some() {
        spec.push(("ring", UINT16));
    }
    let echo_field = 4 + with_time as usize;
    cloud_message(
        Header::at(stamp_s, frame_id),
        packed(&spec),
        cloud.points.len(),
        |k, w| {
            let p = &cloud.points[k];
            let q = sensor_from_cloud * Point3::from(p.position);
            w.f32(0, q.x as f32);
            w.f32(1, q.y as f32);
            w.f32(2, q.z as f32);
            w.f32(3, p.intensity);
            if with_time {
                w.f32(4, (p.time_s - stamp_s) as f32);
            }
            w.put(echo_field, &[p.echo]);
            if let Some(n) = beams_per_layer {
                w.put(
                    echo_field + 1,
                    &((p.beam as usize / n.max(1)) as u16).to_le_bytes(),
                );
            }
        },
    )
}

/// A stereo cloud as `PointCloud2` in `frame_id` (the frame of its points): `x y z disparity
/// cost` (float32) and the left image's `row col` (uint32).
pub fn stereo_cloud(cloud: &StereoCloud, stamp_s: f64, frame_id: &str) -> PointCloud2 {
    let spec = [
        ("x", FLOAT32),
        ("y", FLOAT32),
        ("z", FLOAT32),
        ("disparity", FLOAT32),
        ("cost", FLOAT32),
        ("row", UINT32),
        ("col", UINT32),
    ];
    cloud_message(
        Header::at(stamp_s, frame_id),
        packed(&spec),
        cloud.points.len(),
        |k, w| {
            let p = &cloud.points[k];
            for a in 0..3 {
                w.f32(a, p.position[a] as f32);
            }
            w.f32(3, p.disparity);
            w.f32(4, p.cost);
            w.put(5, &p.row.to_le_bytes());
            w.put(6, &p.col.to_le_bytes());
        },
    )
}

/// A voxel map as `PointCloud2` of voxel centres in `frame_id` (the fusion space's frame): its
/// occupied and free voxels, each place once (at the finest level covering it), with `x y z
/// size` (float32), `level` and `state` (uint8: 1 occupied, 2 free) and, when the masses are
/// given, `m_occupied m_free` (float32).
pub fn voxel_map(
    space: &FusionSpace,
    states: &StateMap,
    evidence: Option<&EvidenceMap>,
    stamp_s: f64,
    frame_id: &str,
) -> PointCloud2 {
    let mut voxels = Vec::new();
    for k in 0..space.levels().len() {
        for (li, s) in states.levels[k].iter().enumerate() {
            if *s != VoxelState::Unknown && !space.is_covered(k, li) {
                voxels.push((k, li, *s));
            }
        }
    }
    let mut spec = vec![
        ("x", FLOAT32),
        ("y", FLOAT32),
        ("z", FLOAT32),
        ("size", FLOAT32),
        ("level", UINT8),
        ("state", UINT8),
    ];
    if evidence.is_some() {
        spec.extend([("m_occupied", FLOAT32), ("m_free", FLOAT32)]);
    }
    cloud_message(
        Header::at(stamp_s, frame_id),
        packed(&spec),
        voxels.len(),
        |n, w| {
            let (k, li, s) = voxels[n];
            let grid = &space.levels()[k];
            let c = grid.center(grid.unlinear(li));
            for (a, v) in c.iter().enumerate() {
                w.f32(a, *v as f32);
            }
            w.f32(3, grid.voxel_size[0] as f32);
            w.put(4, &[k as u8]);
            w.put(5, &[if s == VoxelState::Occupied { 1 } else { 2 }]);
            if let Some(e) = evidence {
                w.f32(6, e.occupied[k][li]);
                w.f32(7, e.free[k][li]);
            }
        },
    )
}

/// An image message of `encoding` whose pixels take `bytes` bytes each, little-endian.
fn image_message<T: Copy, const N: usize>(
    image: &pipeline::Image<T>,
    encoding: &str,
    bytes: impl Fn(T) -> [u8; N],
    stamp_s: f64,
    frame_id: &str,
) -> Image {
    Image {
        header: Header::at(stamp_s, frame_id),
        height: image.height() as u32,
        width: image.width() as u32,
        encoding: encoding.into(),
        is_bigendian: 0,
        step: (N * image.width()) as u32,
        data: RosBytes(image.as_slice().iter().flat_map(|v| bytes(*v)).collect()),
    }
}

/// A 16-bit image (`mono16`, little-endian) in the camera's optical frame.
pub fn image_mono16(image: &pipeline::Image<u16>, stamp_s: f64, frame_id: &str) -> Image {
    image_message(image, "mono16", u16::to_le_bytes, stamp_s, frame_id)
}

/// Raw counts held as floats (whole numbers within 0..65535) as a `mono16` image.
pub fn counts_mono16(counts: &pipeline::Image<f32>, stamp_s: f64, frame_id: &str) -> Image {
    image_mono16(
        &counts.map(|v| v.round().clamp(0.0, 65535.0) as u16),
        stamp_s,
        frame_id,
    )
}

/// An 8-bit image (`mono8`).
pub fn image_mono8(image: &pipeline::Image<u8>, stamp_s: f64, frame_id: &str) -> Image {
    image_message(image, "mono8", |v| [v], stamp_s, frame_id)
}

/// A float image (`32FC1`, little-endian; depth in metres, invalid as +inf).
pub fn image_32fc1(image: &pipeline::Image<f32>, stamp_s: f64, frame_id: &str) -> Image {
    image_message(image, "32FC1", f32::to_le_bytes, stamp_s, frame_id)
}

/// The camera's `CameraInfo` (`plumb_bob`: the seed's radial k1, k2 of normalised coordinates,
/// no tangential terms; the projection of the undistorted pinhole, no rectification).
pub fn camera_info(camera: &CameraEntry, stamp_s: f64, frame_id: &str) -> CameraInfo {
    let (fx, fy, cx, cy) = (camera.fx, camera.fy, camera.cx, camera.cy);
    CameraInfo {
        header: Header::at(stamp_s, frame_id),
        height: camera.height as u32,
        width: camera.width as u32,
        distortion_model: "plumb_bob".into(),
        d: vec![camera.k1, camera.k2, 0.0, 0.0, 0.0],
        k: [fx, 0.0, cx, 0.0, fy, cy, 0.0, 0.0, 1.0],
        r: [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0],
        p: [fx, 0.0, cx, 0.0, 0.0, fy, cy, 0.0, 0.0, 0.0, 1.0, 0.0],
        binning_x: 0,
        binning_y: 0,
        roi: RegionOfInterest::default(),
    }
}

/// `parent_from_child` as a stamped transform.
pub fn transform(
    parent: &str,
    child: &str,
    parent_from_child: &Isometry3<f64>,
    stamp_s: f64,
) -> TransformStamped {
    let t = parent_from_child.translation.vector;
    let q = parent_from_child.rotation;
    TransformStamped {
        header: Header::at(stamp_s, parent),
        child_frame_id: child.into(),
        transform: Transform {
            translation: Vector3 {
                x: t.x,
                y: t.y,
                z: t.z,
            },
            rotation: Quaternion {
                x: q.i,
                y: q.j,
                z: q.k,
                w: q.w,
            },
        },
    }
}

/// A transform's isometry (parent from child); a rotation that is not a unit quaternion is an
/// error naming `what`.
pub fn isometry_of(t: &Transform, what: &str) -> Result<Isometry3<f64>, EvalError> {
    let (v, r) = (t.translation, t.rotation);
    let q = nalgebra::Quaternion::new(r.w, r.x, r.y, r.z);
    let n = q.norm();
    let finite = [v.x, v.y, v.z, r.x, r.y, r.z, r.w].iter().all(|x| x.is_finite());
    if !finite || (n - 1.0).abs() > 1e-3 {
        return Err(EvalError::Usage(format!(
            "{what}: the transform needs a finite translation and a unit rotation (|q| = {n})"
        )));
    }
    Ok(Isometry3::from_parts(
        Translation3::new(v.x, v.y, v.z),
        UnitQuaternion::from_quaternion(q),
    ))
}

/// Reads one field of every point of a `PointCloud2` as f64 (any numeric datatype; `None`
/// when the cloud has no such field).
fn column(msg: &PointCloud2, name: &str, what: &str) -> Result<Option<Vec<f64>>, EvalError> {
    let Some(f) = msg.fields.iter().find(|f| f.name.0 == name) else {
        return Ok(None);
    };
    let size = datatype_size(f.datatype);
    let step = msg.point_step as usize;
    if size == 0 || f.offset as usize + size > step {
        return Err(EvalError::Usage(format!(
            "{what}: field {name} (datatype {}, offset {}) does not fit a point of {step} bytes",
            f.datatype, f.offset
        )));
    }
    let o = f.offset as usize;
    let big = msg.is_bigendian;
    let read = |b: &[u8]| -> f64 {
        macro_rules! num {
            ($t:ty) => {{
                let a = b[o..o + size].try_into().unwrap_or_default();
                (if big {
                    <$t>::from_be_bytes(a)
                } else {
                    <$t>::from_le_bytes(a)
                }) as f64
            }};
        }
        match f.datatype {
            1 => num!(i8),
            2 => num!(u8),
            3 => num!(i16),
            4 => num!(u16),
            5 => num!(i32),
            6 => num!(u32),
            7 => num!(f32),
            _ => num!(f64),
        }
    };
    Ok(Some(msg.data.0.chunks_exact(step).map(read).collect()))
}

/// Checks a cloud's size fields against its data; the point count.
fn point_count(msg: &PointCloud2, what: &str) -> Result<usize, EvalError> {
    let n = (msg.width as usize).checked_mul(msg.height as usize);
    let step = msg.point_step as usize;
    match n.and_then(|n| n.checked_mul(step)) {
        Some(bytes) if step > 0 && bytes == msg.data.0.len() && n.unwrap_or(0) <= MAX_POINTS => {
            Ok(n.unwrap_or(0))
        }
        _ => Err(EvalError::Usage(format!(
            "{what}: {} x {} points of {step} bytes do not match its {} bytes of data (or exceed {MAX_POINTS} points)",
            msg.width,
            msg.height,
            msg.data.0.len()
        ))),
    }
}

/// A `PointCloud2` of LIDAR returns (fields `x y z intensity`, optional `time` after the
/// stamp, `echo`) as a cloud in the message's frame, its origin at the frame's origin; beam
/// times on the recording's clock. Non-finite positions or intensities are an error.
pub fn cloud_of(msg: &PointCloud2, what: &str) -> Result<PointCloud, EvalError> {
    point_count(msg, what)?;
    let need = |name: &str| -> Result<Vec<f64>, EvalError> {
        column(msg, name, what)?
            .ok_or_else(|| EvalError::Usage(format!("{what}: the cloud has no field '{name}'")))
    };
    let (x, y, z, i) = (need("x")?, need("y")?, need("z")?, need("intensity")?);
    let time = column(msg, "time", what)?;
    let echo = column(msg, "echo", what)?;
    let stamp = msg.header.stamp.seconds();
    let mut points = Vec::with_capacity(x.len());
    for k in 0..x.len() {
        let position = Point3::new(x[k], y[k], z[k]);
        if !(position.iter().all(|v| v.is_finite()) && i[k].is_finite()) {
            return Err(EvalError::Usage(format!(
                "{what}: point {k} has a non-finite position or intensity"
            )));
        }
        points.push(LidarPoint {
            position,
            range_m: (x[k] * x[k] + y[k] * y[k] + z[k] * z[k]).sqrt(),
            intensity: i[k] as f32,
            echo: echo.as_ref().map_or(0, |e| e[k] as u8),
            scan: 0,
            beam: k as u32,
            time_s: stamp + time.as_ref().map_or(0.0, |t| t[k]),
            label: ReturnLabel::Unknown,
        });
    }
    Ok(PointCloud {
        points,
        origin: Point3::origin(),
    })
}

/// A `PointCloud2` of stereo points (fields `x y z disparity cost`, optional `row col`) in
/// the message's frame.
pub fn stereo_cloud_of(msg: &PointCloud2, what: &str) -> Result<StereoCloud, EvalError> {
    point_count(msg, what)?;
    let need = |name: &str| -> Result<Vec<f64>, EvalError> {
        column(msg, name, what)?
            .ok_or_else(|| EvalError::Usage(format!("{what}: the cloud has no field '{name}'")))
    };
    let (x, y, z, d, c) = (
        need("x")?,
        need("y")?,
        need("z")?,
        need("disparity")?,
        need("cost")?,
    );
    let row = column(msg, "row", what)?;
    let col = column(msg, "col", what)?;
    let mut points = Vec::with_capacity(x.len());
    for k in 0..x.len() {
        let position = Point3::new(x[k], y[k], z[k]);
        if !(position.iter().all(|v| v.is_finite()) && d[k].is_finite() && c[k].is_finite()) {
            return Err(EvalError::Usage(format!(
                "{what}: point {k} has a non-finite position, disparity or cost"
            )));
        }
        points.push(StereoPoint {
            position,
            disparity: d[k] as f32,
            cost: c[k] as f32,
            row: row.as_ref().map_or(0, |r| r[k] as u32),
            col: col.as_ref().map_or(0, |r| r[k] as u32),
        });
    }
    Ok(StereoCloud {
        points,
        origin: Point3::origin(),
    })
}

/// A `mono16`, `mono8` or `32FC1` image as floats (raw counts, grey levels or metres).
pub fn image_of(msg: &Image, what: &str) -> Result<pipeline::Image<f32>, EvalError> {
    let (w, h) = (msg.width as usize, msg.height as usize);
    let bytes = match msg.encoding.0.as_str() {
        "mono8" | "8UC1" => 1,
        "mono16" | "16UC1" => 2,
        "32FC1" => 4,
        other => {
            return Err(EvalError::Usage(format!(
                "{what}: image encoding '{other}' is not taken (mono8, mono16, 32FC1)"
            )));
        }
    };
    let step = msg.step as usize;
    let fits = w
        .checked_mul(h)
        .is_some_and(|n| n > 0 && n <= pipeline::MAX_IMAGE_PIXELS)
        && step >= w * bytes
        && step.checked_mul(h) == Some(msg.data.0.len());
    if !fits {
        return Err(EvalError::Usage(format!(
            "{what}: a {w} x {h} image of row step {step} does not match its {} bytes (or exceeds the pixel limit)",
            msg.data.0.len()
        )));
    }
    let big = msg.is_bigendian != 0;
    let mut data = Vec::with_capacity(w * h);
    for row in msg.data.0.chunks_exact(step) {
        for px in row[..w * bytes].chunks_exact(bytes) {
            let v = match bytes {
                1 => f32::from(px[0]),
                2 => {
                    let a = [px[0], px[1]];
                    f32::from(if big {
                        u16::from_be_bytes(a)
                    } else {
                        u16::from_le_bytes(a)
                    })
                }
                _ => {
                    let a = [px[0], px[1], px[2], px[3]];
                    if big {
                        f32::from_be_bytes(a)
                    } else {
                        f32::from_le_bytes(a)
                    }
                }
            };
            data.push(v);
        }
    }
    Ok(pipeline::Image::from_vec(w, h, data)?)
}

/// The seconds of a header's stamp.
pub fn stamp_s(header: &Header) -> f64 {
    header.stamp.seconds()
}
