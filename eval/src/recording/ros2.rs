//! The ROS 2 messages a recording carries, CDR-encoded (little-endian, with the 4-byte
//! encapsulation header) by the `cdr` crate, with their `ros2msg` schema texts.
//!
//! Field order and types follow the ROS 2 (Humble and later) message definitions, so a
//! standard reader (Foxglove, `ros2 bag`, the Python `mcap-ros2-support`) decodes them. Strings
//! and byte arrays are read as CDR sequences, so a length a hostile file claims is never
//! allocated before its bytes are there.

use crate::EvalError;
use serde::de::{SeqAccess, Visitor};
use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// A ROS 2 message type: its full name and its `ros2msg` schema (the type's definition followed
/// by every type it uses, each after a separator line, as `ros2 bag` writes them).
pub trait RosMessage: Serialize + for<'de> Deserialize<'de> {
    /// `package/msg/Type`.
    const NAME: &'static str;
    /// The `ros2msg` schema text.
    fn schema() -> String;
}

/// The separator between the definitions of a `ros2msg` schema.
const SEPARATOR: &str = "================================================================================";

/// A schema text: `main`, then each `(name, definition)` dependency.
fn schema_of(main: &str, deps: &[(&str, &str)]) -> String {
    let mut s = main.to_string();
    for (name, def) in deps {
        s.push_str(&format!("\n{SEPARATOR}\nMSG: {name}\n{def}"));
    }
    s
}

const TIME: (&str, &str) = ("builtin_interfaces/Time", "int32 sec\nuint32 nanosec\n");
const HEADER: (&str, &str) = (
    "std_msgs/Header",
    "builtin_interfaces/Time stamp\nstring frame_id\n",
);
const POINT_FIELD: (&str, &str) = (
    "sensor_msgs/PointField",
    "uint8 INT8=1\nuint8 UINT8=2\nuint8 INT16=3\nuint8 UINT16=4\nuint8 INT32=5\nuint8 UINT32=6\n\
     uint8 FLOAT32=7\nuint8 FLOAT64=8\nstring name\nuint32 offset\nuint8 datatype\nuint32 count\n",
);
const ROI: (&str, &str) = (
    "sensor_msgs/RegionOfInterest",
    "uint32 x_offset\nuint32 y_offset\nuint32 height\nuint32 width\nbool do_rectify\n",
);
const VECTOR3: (&str, &str) = ("geometry_msgs/Vector3", "float64 x\nfloat64 y\nfloat64 z\n");
const QUATERNION: (&str, &str) = (
    "geometry_msgs/Quaternion",
    "float64 x 0\nfloat64 y 0\nfloat64 z 0\nfloat64 w 1\n",
);
const TRANSFORM: (&str, &str) = (
    "geometry_msgs/Transform",
    "geometry_msgs/Vector3 translation\ngeometry_msgs/Quaternion rotation\n",
);
const TRANSFORM_STAMPED: (&str, &str) = (
    "geometry_msgs/TransformStamped",
    "std_msgs/Header header\nstring child_frame_id\ngeometry_msgs/Transform transform\n",
);

/// A CDR string (`string`), read as a bounded sequence of bytes.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct RosString(pub String);

impl From<&str> for RosString {
    fn from(s: &str) -> Self {
        Self(s.to_string())
    }
}

impl Serialize for RosString {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(&self.0)
    }
}

impl<'de> Deserialize<'de> for RosString {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        // A CDR string is a sequence of bytes ending in a NUL (its length counts the NUL).
        let mut bytes = RosBytes::deserialize(d)?.0;
        if bytes.pop() != Some(0) {
            return Err(serde::de::Error::custom("string without its terminating NUL"));
        }
        String::from_utf8(bytes)
            .map(Self)
            .map_err(|_| serde::de::Error::custom("string is not UTF-8"))
    }
}

/// A CDR `uint8[]`: written in one piece, read element by element into a buffer that grows
/// only with the bytes actually present.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct RosBytes(pub Vec<u8>);

impl Serialize for RosBytes {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_bytes(&self.0)
    }
}

impl<'de> Deserialize<'de> for RosBytes {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct Bytes;
        impl<'de> Visitor<'de> for Bytes {
            type Value = Vec<u8>;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a sequence of bytes")
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Vec<u8>, A::Error> {
                // The claimed length is not trusted for the allocation (at most 1 MiB ahead).
                let mut v = Vec::with_capacity(seq.size_hint().unwrap_or(0).min(1 << 20));
                while let Some(b) = seq.next_element::<u8>()? {
                    v.push(b);
                }
                Ok(v)
            }
        }
        d.deserialize_seq(Bytes).map(Self)
    }
}

/// `builtin_interfaces/Time`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Time {
    /// Seconds.
    pub sec: i32,
    /// Nanoseconds within the second.
    pub nanosec: u32,
}

impl Time {
    /// The time `t_s` seconds after the clock's zero (the simulation clock; negative and
    /// non-finite times are 0).
    pub fn from_seconds(t_s: f64) -> Self {
        let ns = nanoseconds(t_s);
        Self {
            sec: (ns / 1_000_000_000).min(i32::MAX as u64) as i32,
            nanosec: (ns % 1_000_000_000) as u32,
        }
    }

    /// Seconds since the clock's zero.
    pub fn seconds(&self) -> f64 {
        f64::from(self.sec) + f64::from(self.nanosec) * 1e-9
    }
}

/// `t_s` seconds as whole nanoseconds (MCAP log times; negative and non-finite give 0).
pub fn nanoseconds(t_s: f64) -> u64 {
    if t_s.is_finite() && t_s > 0.0 {
        (t_s * 1e9).round().min(u64::MAX as f64) as u64
    } else {
        0
    }
}

/// `std_msgs/Header`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Header {
    /// When the data was taken.
    pub stamp: Time,
    /// The frame the data are in.
    pub frame_id: RosString,
}

impl Header {
    /// A header at `t_s` in `frame_id`.
    pub fn at(t_s: f64, frame_id: &str) -> Self {
        Self {
            stamp: Time::from_seconds(t_s),
            frame_id: frame_id.into(),
        }
    }
}

/// `sensor_msgs/PointField` datatype `UINT8`.
pub const UINT8: u8 = 2;
/// `sensor_msgs/PointField` datatype `UINT16`.
pub const UINT16: u8 = 4;
/// `sensor_msgs/PointField` datatype `UINT32`.
pub const UINT32: u8 = 6;
/// `sensor_msgs/PointField` datatype `FLOAT32`.
pub const FLOAT32: u8 = 7;
/// `sensor_msgs/PointField` datatype `FLOAT64`.
pub const FLOAT64: u8 = 8;

/// Bytes of one value of a `PointField` datatype (0 for an unknown one).
pub fn datatype_size(datatype: u8) -> usize {
    match datatype {
        1 | 2 => 1,
        3 | 4 => 2,
        5..=7 => 4,
        8 => 8,
        _ => 0,
    }
}

/// `sensor_msgs/PointField`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct PointField {
    /// Field name (`x`, `intensity`...).
    pub name: RosString,
    /// Offset within a point, bytes.
    pub offset: u32,
    /// Datatype (`FLOAT32`...).
    pub datatype: u8,
    /// Values per point.
    pub count: u32,
}

/// `sensor_msgs/PointCloud2`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct PointCloud2 {
    /// Stamp and frame.
    pub header: Header,
    /// Rows (1: unordered).
    pub height: u32,
    /// Points per row.
    pub width: u32,
    /// The fields of a point.
    pub fields: Vec<PointField>,
    /// Byte order of the data.
    pub is_bigendian: bool,
    /// Bytes per point.
    pub point_step: u32,
    /// Bytes per row.
    pub row_step: u32,
    /// The points.
    pub data: RosBytes,
    /// No invalid points.
    pub is_dense: bool,
}

impl RosMessage for PointCloud2 {
    const NAME: &'static str = "sensor_msgs/msg/PointCloud2";
    fn schema() -> String {
        schema_of(
            "std_msgs/Header header\nuint32 height\nuint32 width\nsensor_msgs/PointField[] fields\n\
             bool is_bigendian\nuint32 point_step\nuint32 row_step\nuint8[] data\nbool is_dense\n",
            &[HEADER, TIME, POINT_FIELD],
        )
    }
}

/// `sensor_msgs/Image`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Image {
    /// Stamp and the camera's optical frame.
    pub header: Header,
    /// Rows.
    pub height: u32,
    /// Columns.
    pub width: u32,
    /// `mono16`, `mono8`, `32FC1`...
    pub encoding: RosString,
    /// Byte order of multi-byte pixels.
    pub is_bigendian: u8,
    /// Bytes per row.
    pub step: u32,
    /// The pixels, row-major.
    pub data: RosBytes,
}

impl RosMessage for Image {
    const NAME: &'static str = "sensor_msgs/msg/Image";
    fn schema() -> String {
        schema_of(
            "std_msgs/Header header\nuint32 height\nuint32 width\nstring encoding\nuint8 is_bigendian\n\
             uint32 step\nuint8[] data\n",
            &[HEADER, TIME],
        )
    }
}

/// `sensor_msgs/RegionOfInterest`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct RegionOfInterest {
    /// Left column.
    pub x_offset: u32,
    /// Top row.
    pub y_offset: u32,
    /// Rows (0: the whole image).
    pub height: u32,
    /// Columns (0: the whole image).
    pub width: u32,
    /// Whether the region is to be rectified.
    pub do_rectify: bool,
}

/// `sensor_msgs/CameraInfo`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct CameraInfo {
    /// Stamp and the camera's optical frame.
    pub header: Header,
    /// Rows.
    pub height: u32,
    /// Columns.
    pub width: u32,
    /// `plumb_bob` (k1, k2, t1, t2, k3).
    pub distortion_model: RosString,
    /// Distortion coefficients.
    pub d: Vec<f64>,
    /// Intrinsic matrix, row-major 3x3.
    pub k: [f64; 9],
    /// Rectification rotation, row-major 3x3.
    pub r: [f64; 9],
    /// Projection matrix, row-major 3x4.
    pub p: [f64; 12],
    /// Horizontal binning.
    pub binning_x: u32,
    /// Vertical binning.
    pub binning_y: u32,
    /// Region of interest.
    pub roi: RegionOfInterest,
}

impl RosMessage for CameraInfo {
    const NAME: &'static str = "sensor_msgs/msg/CameraInfo";
    fn schema() -> String {
        schema_of(
            "std_msgs/Header header\nuint32 height\nuint32 width\nstring distortion_model\nfloat64[] d\n\
             float64[9] k\nfloat64[9] r\nfloat64[12] p\nuint32 binning_x\nuint32 binning_y\n\
             sensor_msgs/RegionOfInterest roi\n",
            &[HEADER, TIME, ROI],
        )
    }
}

/// `geometry_msgs/Vector3`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Vector3 {
    /// x.
    pub x: f64,
    /// y.
    pub y: f64,
    /// z.
    pub z: f64,
}

/// `geometry_msgs/Quaternion`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Quaternion {
    /// x.
    pub x: f64,
    /// y.
    pub y: f64,
    /// z.
    pub z: f64,
    /// w.
    pub w: f64,
}

/// `geometry_msgs/Transform`: maps a point in the child frame into the parent frame.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Transform {
    /// Translation, m.
    pub translation: Vector3,
    /// Rotation.
    pub rotation: Quaternion,
}

/// `geometry_msgs/TransformStamped`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TransformStamped {
    /// Stamp and the parent frame.
    pub header: Header,
    /// The child frame.
    pub child_frame_id: RosString,
    /// Parent from child.
    pub transform: Transform,
}

/// `tf2_msgs/TFMessage`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct TfMessage {
    /// The transforms.
    pub transforms: Vec<TransformStamped>,
}

impl RosMessage for TfMessage {
    const NAME: &'static str = "tf2_msgs/msg/TFMessage";
    fn schema() -> String {
        schema_of(
            "geometry_msgs/TransformStamped[] transforms\n",
            &[TRANSFORM_STAMPED, HEADER, TIME, TRANSFORM, VECTOR3, QUATERNION],
        )
    }
}

/// `message` CDR-encoded (little-endian, with its encapsulation header).
pub fn encode<M: RosMessage>(message: &M) -> Result<Vec<u8>, EvalError> {
    cdr::serialize::<_, _, cdr::CdrLe>(message, cdr::Infinite)
        .map_err(|e| EvalError::Usage(format!("encoding a {}: {e}", M::NAME)))
}

/// A CDR-encoded message decoded (either byte order); `what` names it in the error.
pub fn decode<M: RosMessage>(bytes: &[u8], what: &str) -> Result<M, EvalError> {
    cdr::deserialize::<M>(bytes)
        .map_err(|e| EvalError::Usage(format!("{what}: not a valid {}: {e}", M::NAME)))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The encoding is the ROS 2 wire format: header 00 01 00 00, then the fields aligned to
    /// their size from the end of the header, strings with length and NUL.
    #[test]
    fn header_encodes_as_ros2_cdr() {
        let h = Header::at(1.5, "ab");
        let bytes = cdr::serialize::<_, _, cdr::CdrLe>(&h, cdr::Infinite).expect("encode");
        assert_eq!(
            bytes,
            [
                0, 1, 0, 0, 1, 0, 0, 0, 0x00, 0x65, 0xcd, 0x1d, 3, 0, 0, 0, b'a', b'b', 0
            ]
        );
    }

    /// Every message comes back field for field.
    #[test]
    fn messages_round_trip() {
        let cloud = PointCloud2 {
            header: Header::at(3.25, "lidar"),
            height: 1,
            width: 2,
            fields: vec![PointField {
                name: "x".into(),
                offset: 0,
                datatype: FLOAT32,
                count: 1,
            }],
            is_bigendian: false,
            point_step: 4,
            row_step: 8,
            data: RosBytes(vec![1, 2, 3, 4, 5, 6, 7, 8]),
            is_dense: true,
        };
        let back: PointCloud2 = decode(&encode(&cloud).expect("encode"), "cloud").expect("decode");
        assert_eq!(back, cloud);
        let info = CameraInfo {
            header: Header::at(0.0, "cam"),
            height: 240,
            width: 320,
            distortion_model: "plumb_bob".into(),
            d: vec![0.1, -0.2, 0.0, 0.0, 0.0],
            k: [1.0, 0.0, 2.0, 0.0, 3.0, 4.0, 0.0, 0.0, 1.0],
            r: [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0],
            p: [5.0; 12],
            binning_x: 0,
            binning_y: 0,
            roi: RegionOfInterest::default(),
        };
        let back: CameraInfo = decode(&encode(&info).expect("encode"), "info").expect("decode");
        assert_eq!(back, info);
        let tf = TfMessage {
            transforms: vec![TransformStamped {
                header: Header::at(1.0, "world"),
                child_frame_id: "base_link".into(),
                transform: Transform {
                    translation: Vector3 {
                        x: 1.0,
                        y: 2.0,
                        z: 3.0,
                    },
                    rotation: Quaternion {
                        x: 0.0,
                        y: 0.0,
                        z: 0.0,
                        w: 1.0,
                    },
                },
            }],
        };
        let back: TfMessage = decode(&encode(&tf).expect("encode"), "tf").expect("decode");
        assert_eq!(back, tf);
    }

    /// A byte array that claims more bytes than the message holds is an error, not a 4 GiB
    /// allocation.
    #[test]
    fn hostile_lengths_are_errors() {
        let mut bytes = encode(&Image {
            data: RosBytes(vec![7; 16]),
            ..Default::default()
        })
        .expect("encode");
        let n = bytes.len();
        // The data's length field sits 4 + 16 bytes before the end.
        bytes[n - 20..n - 16].copy_from_slice(&u32::MAX.to_le_bytes());
        assert!(decode::<Image>(&bytes, "image").is_err());
    }
}
