//! Point clouds as PLY files (binary little-endian written; ASCII and binary little-endian
//! read).

use crate::PipelineError;
use crate::lidar::{LidarPoint, PointCloud, ReturnLabel};
use nalgebra::Point3;
use std::io::Write;
use std::path::Path;

/// Writes a LIDAR cloud as binary PLY with the vertex properties `x y z` (float),
/// `intensity` (float), `echo` (uchar), `truth` (int: object id, -1 smoke, -2 unknown) and
/// `time` (double: when the beam was fired, s).
/// The emitter origin is recorded in a `comment origin x y z` line.
pub fn write_lidar_ply(path: &Path, cloud: &PointCloud) -> Result<(), PipelineError> {
    let header = BinaryPly {
        what: "LIDAR cloud",
        origin: cloud.origin,
        vertices: cloud.points.len(),
        properties: "property float intensity\nproperty uchar echo\nproperty int truth\nproperty double time\n",
        vertex_bytes: 29,
    };
    header.write(path, |bytes| {
        for p in &cloud.points {
            push_position(bytes, &p.position);
            bytes.extend_from_slice(&p.intensity.to_le_bytes());
            bytes.push(p.echo);
            bytes.extend_from_slice(&p.label.code().to_le_bytes());
            bytes.extend_from_slice(&p.time_s.to_le_bytes());
        }
    })
}

/// Writes a stereo cloud as binary PLY with `x y z disparity cost` (float) and the camera
/// origin in a `comment origin x y z` line.
pub fn write_stereo_ply(path: &Path, cloud: &crate::stereo::StereoCloud) -> Result<(), PipelineError> {
    let header = BinaryPly {
        what: "LWIR stereo cloud",
        origin: cloud.origin,
        vertices: cloud.points.len(),
        properties: "property float disparity\nproperty float cost\n",
        vertex_bytes: 20,
    };
    header.write(path, |bytes| {
        for p in &cloud.points {
            push_position(bytes, &p.position);
            bytes.extend_from_slice(&p.disparity.to_le_bytes());
            bytes.extend_from_slice(&p.cost.to_le_bytes());
        }
    })
}

/// The header of a binary little-endian PLY cloud that smokebench writes: a comment naming
/// it, the origin's comment, then `x y z` (float) and its other vertex `properties` (their
/// header lines).
struct BinaryPly {
    what: &'static str,
    origin: Point3<f64>,
    vertices: usize,
    properties: &'static str,
    vertex_bytes: usize,
}

impl BinaryPly {
    /// Writes the header and the vertices (`vertices` appends them, in the properties' order)
    /// to `path`.
    fn write(&self, path: &Path, vertices: impl FnOnce(&mut Vec<u8>)) -> Result<(), PipelineError> {
        let mut bytes: Vec<u8> = Vec::with_capacity(64 + self.vertices * self.vertex_bytes);
        let o = self.origin;
        write!(
            bytes,
            "ply\nformat binary_little_endian 1.0\ncomment smokebench {}\ncomment origin {} {} {}\n\
             element vertex {}\nproperty float x\nproperty float y\nproperty float z\n{}end_header\n",
            self.what, o[0], o[1], o[2], self.vertices, self.properties
        )
        .map_err(|e| PipelineError::file(path, e))?;
        vertices(&mut bytes);
        std::fs::write(path, bytes).map_err(|e| PipelineError::file(path, e))
    }
}

/// Appends a position's coordinates as three little-endian floats.
#[inline]
fn push_position(bytes: &mut Vec<u8>, position: &Point3<f64>) {
    for c in position.iter() {
        bytes.extend_from_slice(&(*c as f32).to_le_bytes());
    }
}

/// A vertex table read from a PLY file: property names and one row of values per vertex.
#[derive(Clone, Debug, PartialEq)]
pub struct PlyTable {
    /// Property names in file order.
    pub names: Vec<String>,
    /// Values, one row per vertex.
    pub rows: Vec<Vec<f64>>,
    /// `comment` lines of the header.
    pub comments: Vec<String>,
}

impl PlyTable {
    /// The column of property `name`, or an error naming the file and the property.
    pub fn column(&self, path: &Path, name: &str) -> Result<usize, PipelineError> {
        self.names.iter().position(|n| n == name).ok_or_else(|| {
            PipelineError::file(
                path,
                format!(
                    "PLY has no vertex property '{name}' (has: {})",
                    self.names.join(", ")
                ),
            )
        })
    }
}

/// Reads the vertex element of an ASCII or binary little-endian PLY file (see [`parse_ply`]).
pub fn read_ply(path: &Path) -> Result<PlyTable, PipelineError> {
    let bytes = std::fs::read(path).map_err(|e| PipelineError::file(path, e))?;
    parse_ply(&bytes, path)
}

/// Parses the vertex element of the bytes of an ASCII or binary little-endian PLY file;
/// `path` names it in errors. The header's vertex count is checked against the body before
/// anything is allocated, a body longer than the header says is refused, and every value must
/// be a finite number (a NaN or infinite value is refused naming the vertex and property).
///
/// ```
/// let text = "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nend_header\n1.5\nnan\n";
/// let e = pipeline::io::parse_ply(text.as_bytes(), "c.ply".as_ref()).unwrap_err().to_string();
/// assert!(e.contains("c.ply") && e.contains("vertex 1") && e.contains("'x'"), "{e}");
/// ```
pub fn parse_ply(bytes: &[u8], path: &Path) -> Result<PlyTable, PipelineError> {
    let err = |m: String| PipelineError::file(path, m);
    let end = bytes
        .windows(11)
        .position(|w| w == b"end_header\n")
        .ok_or_else(|| err("no 'end_header' line: not a PLY file".into()))?;
    let header = PlyHeader::parse(&String::from_utf8_lossy(&bytes[..end]), &err)?;
    let body = &bytes[end + 11..];
    // The header's count against what the body can hold, before anything is allocated: an
    // ASCII value takes at least two bytes (a digit and a separator), a binary row its stride.
    let (count, props) = (header.count, &header.props);
    let most = match header.format.as_str() {
        "ascii" => (body.len() + 1) / (2 * props.len().max(1)),
        _ => usize::MAX,
    };
    if count > most {
        return Err(err(format!(
            "the header claims {count} vertices, but the {}-byte body holds at most {most}",
            body.len()
        )));
    }
    let rows = match header.format.as_str() {
        "ascii" => header.ascii_rows(body, &err)?,
        "binary_little_endian" => header.binary_rows(body, &err)?,
        other => {
            return Err(err(format!(
                "PLY format '{other}' is not supported (ascii, binary_little_endian)"
            )));
        }
    };
    Ok(PlyTable {
        names: header.props.into_iter().map(|(_, n)| n).collect(),
        rows,
        comments: header.comments,
    })
}

/// Makes the error of a PLY file, naming it.
type PlyError<'a> = dyn Fn(String) -> PipelineError + 'a;

/// A PLY header: the format, the vertex element's count and properties (type, name), the
/// comments, and whether other elements follow the vertices.
struct PlyHeader {
    format: String,
    count: usize,
    props: Vec<(String, String)>,
    comments: Vec<String>,
    elements_after_vertex: bool,
}

impl PlyHeader {
    /// The header's lines up to `end_header`: the `ply` magic, one vertex element (no list
    /// properties), no element before it.
    fn parse(header: &str, err: &PlyError) -> Result<Self, PipelineError> {
        let mut lines = header.lines();
        if lines.next().map(str::trim) != Some("ply") {
            return Err(err("missing 'ply' magic".into()));
        }
        let (mut format, mut count, mut in_vertex, mut seen_vertex) = (String::new(), 0usize, false, false);
        let mut elements_after_vertex = false;
        let mut props: Vec<(String, String)> = Vec::new();
        let mut comments = Vec::new();
        for line in lines {
            let f: Vec<&str> = line.split_whitespace().collect();
            match f.as_slice() {
                ["format", fmt, ..] => format = fmt.to_string(),
                ["comment", rest @ ..] => comments.push(rest.join(" ")),
                ["element", name, n] => {
                    in_vertex = *name == "vertex";
                    if in_vertex {
                        if seen_vertex {
                            return Err(err("two vertex elements".into()));
                        }
                        seen_vertex = true;
                        count = n
                            .parse()
                            .map_err(|_| err(format!("element vertex count '{n}' is not a number")))?;
                    } else if seen_vertex {
                        // Elements after the vertices do not affect reading them.
                        in_vertex = false;
                        elements_after_vertex = true;
                    } else {
                        return Err(err(format!(
                            "element '{name}' before the vertices is not supported"
                        )));
                    }
                }
                ["property", "list", ..] if in_vertex => {
                    return Err(err("list properties on vertices are not supported".into()));
                }
                ["property", ty, name] if in_vertex => props.push((ty.to_string(), name.to_string())),
                _ => {}
            }
        }
        if !seen_vertex {
            return Err(err("no vertex element".into()));
        }
        if props.is_empty() && count > 0 {
            return Err(err("the vertex element has no properties".into()));
        }
        Ok(Self {
            format,
            count,
            props,
            comments,
            elements_after_vertex,
        })
    }

    /// The vertices of an ASCII body, whitespace-separated values in the properties' order.
    fn ascii_rows(&self, body: &[u8], err: &PlyError) -> Result<Vec<Vec<f64>>, PipelineError> {
        let (count, props) = (self.count, &self.props);
        let text = String::from_utf8_lossy(body);
        let mut tokens = text.split_whitespace();
        let mut rows = Vec::with_capacity(count);
        for k in 0..count {
            let mut row = Vec::with_capacity(props.len());
            for (_, name) in props {
                let t = tokens
                    .next()
                    .ok_or_else(|| err(format!("vertex {k}: missing value of '{name}'")))?;
                let x: f64 = t
                    .parse()
                    .map_err(|_| err(format!("vertex {k}: '{t}' for '{name}' is not a number")))?;
                if !x.is_finite() {
                    return Err(not_finite(err, k, name, x));
                }
                row.push(x);
            }
            rows.push(row);
        }
        if !self.elements_after_vertex && tokens.next().is_some() {
            return Err(err(format!(
                "the body holds more values than the header's {count} vertices of {} properties",
                props.len()
            )));
        }
        Ok(rows)
    }

    /// The vertices of a little-endian binary body, exactly as long as the header says unless
    /// other elements follow.
    fn binary_rows(&self, body: &[u8], err: &PlyError) -> Result<Vec<Vec<f64>>, PipelineError> {
        let (count, props) = (self.count, &self.props);
        let sizes: Vec<usize> = props
            .iter()
            .map(|(t, _)| binary_size(t).ok_or_else(|| err(format!("unknown PLY type '{t}'"))))
            .collect::<Result<_, _>>()?;
        let stride: usize = sizes.iter().sum();
        let need = stride.saturating_mul(count);
        if body.len() < need {
            return Err(err(format!(
                "binary body has {} bytes, the header's {count} vertices need {need}",
                body.len()
            )));
        }
        if !self.elements_after_vertex && body.len() > need {
            return Err(err(format!(
                "binary body has {} bytes, {} more than the header's {count} vertices",
                body.len(),
                body.len() - need
            )));
        }
        let mut rows = Vec::with_capacity(count);
        for k in 0..count {
            let mut at = k * stride;
            let mut row = Vec::with_capacity(props.len());
            for ((ty, name), s) in props.iter().zip(&sizes) {
                let x = binary_value(ty, &body[at..at + s]);
                if !x.is_finite() {
                    return Err(not_finite(err, k, name, x));
                }
                row.push(x);
                at += s;
            }
            rows.push(row);
        }
        Ok(rows)
    }
}

/// The error of a value that is not a finite number.
fn not_finite(err: &PlyError, k: usize, name: &str, x: f64) -> PipelineError {
    err(format!(
        "vertex {k}: property '{name}' is {x}: PLY values must be finite numbers"
    ))
}

/// Bytes of a PLY scalar type, `None` for an unknown type.
fn binary_size(ty: &str) -> Option<usize> {
    Some(match ty {
        "char" | "uchar" | "int8" | "uint8" => 1,
        "short" | "ushort" | "int16" | "uint16" => 2,
        "int" | "uint" | "float" | "int32" | "uint32" | "float32" => 4,
        "double" | "float64" => 8,
        _ => return None,
    })
}

/// A little-endian value of PLY type `ty` (of [`binary_size`] bytes `b`) as a number.
fn binary_value(ty: &str, b: &[u8]) -> f64 {
    match ty {
        "char" | "int8" => f64::from(b[0] as i8),
        "uchar" | "uint8" => f64::from(b[0]),
        "short" | "int16" => f64::from(i16::from_le_bytes([b[0], b[1]])),
        "ushort" | "uint16" => f64::from(u16::from_le_bytes([b[0], b[1]])),
        "int" | "int32" => f64::from(i32::from_le_bytes([b[0], b[1], b[2], b[3]])),
        "uint" | "uint32" => f64::from(u32::from_le_bytes([b[0], b[1], b[2], b[3]])),
        "float" | "float32" => f64::from(f32::from_le_bytes([b[0], b[1], b[2], b[3]])),
        _ => f64::from_le_bytes([b[0], b[1], b[2], b[3], b[4], b[5], b[6], b[7]]),
    }
}

/// Reads a LIDAR cloud written by [`write_lidar_ply`] (or any PLY with `x y z intensity`;
/// `echo`, `truth` and `time` are optional).
pub fn read_lidar_ply(path: &Path) -> Result<PointCloud, PipelineError> {
    let t = read_ply(path)?;
    let (x, y, z, i) = (
        t.column(path, "x")?,
        t.column(path, "y")?,
        t.column(path, "z")?,
        t.column(path, "intensity")?,
    );
    let echo = t.names.iter().position(|n| n == "echo");
    let truth = t.names.iter().position(|n| n == "truth");
    let time = t.names.iter().position(|n| n == "time");
    let origin = origin_comment(&t).unwrap_or_else(Point3::origin);
    let points = t
        .rows
        .iter()
        .map(|r| {
            let position = Point3::new(r[x], r[y], r[z]);
            let d = (position - origin).norm();
            LidarPoint {
                position,
                range_m: d,
                intensity: r[i] as f32,
                echo: echo.map_or(0, |e| r[e] as u8),
                scan: 0,
                beam: 0,
                time_s: time.map_or(0.0, |c| r[c]),
                label: truth.map_or(ReturnLabel::Unknown, |c| ReturnLabel::from_code(r[c] as i32)),
            }
        })
        .collect();
    Ok(PointCloud { points, origin })
}

/// The `comment origin x y z` line of a PLY file, if any.
fn origin_comment(t: &PlyTable) -> Option<Point3<f64>> {
    t.comments.iter().find_map(|c| {
        let f: Vec<f64> = c
            .strip_prefix("origin ")?
            .split_whitespace()
            .filter_map(|v| v.parse().ok())
            .collect();
        (f.len() == 3).then(|| Point3::new(f[0], f[1], f[2]))
    })
}

/// Reads a stereo cloud written by [`write_stereo_ply`] (or any PLY with
/// `x y z disparity cost`); the camera origin comes from a `comment origin x y z` line, else
/// `[0, 0, 0]` (the camera frame).
pub fn read_stereo_ply(path: &Path) -> Result<crate::stereo::StereoCloud, PipelineError> {
    let t = read_ply(path)?;
    let (x, y, z, d, c) = (
        t.column(path, "x")?,
        t.column(path, "y")?,
        t.column(path, "z")?,
        t.column(path, "disparity")?,
        t.column(path, "cost")?,
    );
    let points = t
        .rows
        .iter()
        .map(|r| crate::stereo::StereoPoint {
            position: Point3::new(r[x], r[y], r[z]),
            disparity: r[d] as f32,
            cost: r[c] as f32,
            row: 0,
            col: 0,
        })
        .collect();
    Ok(crate::stereo::StereoCloud {
        points,
        origin: origin_comment(&t).unwrap_or_else(Point3::origin),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Property: a cloud survives a binary write and read (to f32 precision); ASCII files read;
    /// a missing property is named.
    #[test]
    fn ply_round_trip_and_errors() {
        let dir = std::env::temp_dir().join(format!("pipeline-ply-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let cloud = PointCloud {
            points: vec![LidarPoint {
                position: Point3::new(1.0, 2.5, -0.25),
                range_m: 2.7,
                intensity: 812.0,
                echo: 2,
                scan: 0,
                beam: 0,
                time_s: 92.125,
                label: ReturnLabel::Smoke,
            }],
            origin: Point3::new(0.5, 0.0, 0.48),
        };
        let p = dir.join("c.ply");
        write_lidar_ply(&p, &cloud).unwrap();
        let back = read_lidar_ply(&p).unwrap();
        assert_eq!(back.origin, cloud.origin);
        assert_eq!(back.points[0].position, cloud.points[0].position);
        assert_eq!(back.points[0].echo, 2);
        assert_eq!(back.points[0].label, ReturnLabel::Smoke);
        assert_eq!(
            back.points[0].time_s, 92.125,
            "the beam time survives the round trip"
        );
        let a = dir.join("a.ply");
        std::fs::write(&a, "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty float z\nend_header\n1 2 3\n4 5 6\n").unwrap();
        let t = read_ply(&a).unwrap();
        assert_eq!(t.rows[1], vec![4.0, 5.0, 6.0]);
        let e = read_lidar_ply(&a).unwrap_err().to_string();
        assert!(e.contains("no vertex property 'intensity'"), "{e}");
        let s = dir.join("s.ply");
        let stereo = crate::stereo::StereoCloud {
            points: vec![crate::stereo::StereoPoint {
                position: Point3::new(0.5, -0.25, 3.0),
                disparity: 12.0,
                cost: 48.5,
                row: 3,
                col: 4,
            }],
            origin: Point3::new(0.0, 0.1, 0.57),
        };
        write_stereo_ply(&s, &stereo).unwrap();
        let back = read_stereo_ply(&s).unwrap();
        assert_eq!(back.origin, stereo.origin);
        assert_eq!(
            (
                back.points[0].position,
                back.points[0].disparity,
                back.points[0].cost
            ),
            (Point3::new(0.5, -0.25, 3.0), 12.0, 48.5)
        );
        assert!(
            read_stereo_ply(&a)
                .unwrap_err()
                .to_string()
                .contains("'disparity'")
        );
        std::fs::write(&a, "not a ply").unwrap();
        assert!(read_ply(&a).is_err());
        std::fs::remove_dir_all(&dir).ok();
    }
}
