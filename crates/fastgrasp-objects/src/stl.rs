//! STL reader (binary and ASCII) into a triangle soup (file units); errors name the problem.

use crate::error::ObjectError;
use crate::mesh::Mesh;

/// Parse STL `bytes`; the error ([`ObjectError::Parse`]) says what is wrong and how to fix it.
///
/// Binary is recognised by its size (84 + 50·n bytes for the n triangles its header declares),
/// so a binary file whose header starts with `solid` still reads as binary.
pub fn parse_stl(bytes: &[u8]) -> Result<Mesh, ObjectError> {
    stl_mesh(bytes).map_err(ObjectError::Parse)
}

fn stl_mesh(bytes: &[u8]) -> Result<Mesh, String> {
    if bytes.is_empty() {
        return Err("the file is empty (0 bytes); export the mesh again as STL".into());
    }
    if bytes.len() >= 84 {
        let n = u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as usize;
        if bytes.len() == 84 + 50 * n {
            return parse_binary(bytes, n);
        }
    }
    let head = String::from_utf8_lossy(&bytes[..bytes.len().min(512)]);
    if head.trim_start().starts_with("solid") && std::str::from_utf8(bytes).is_ok() {
        return parse_ascii(std::str::from_utf8(bytes).expect("checked"));
    }
    if bytes.len() < 84 {
        return Err(format!(
            "truncated binary STL: {} bytes, shorter than the 84-byte header; the file was cut off, export it again",
            bytes.len()
        ));
    }
    let n = u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as usize;
    Err(format!(
        "truncated or corrupt binary STL: the header declares {n} triangles ({} bytes) but the file has {} bytes; export it again",
        84u64 + 50 * n as u64,
        bytes.len()
    ))
}

fn parse_binary(bytes: &[u8], n: usize) -> Result<Mesh, String> {
    if n == 0 {
        return Err(
            "binary STL with 0 triangles (empty mesh); export the object's geometry".into(),
        );
    }
    let mut m = Mesh::default();
    for t in 0..n {
        let base = 84 + 50 * t + 12; // skip the normal
        for k in 0..3 {
            let mut v = [0.0; 3];
            for (c, x) in v.iter_mut().enumerate() {
                let o = base + 12 * k + 4 * c;
                *x =
                    f32::from_le_bytes([bytes[o], bytes[o + 1], bytes[o + 2], bytes[o + 3]]) as f64;
            }
            m.vertices.push(v);
        }
        let i = 3 * t as u32;
        m.faces.push([i, i + 1, i + 2]);
    }
    Ok(m)
}

fn parse_ascii(text: &str) -> Result<Mesh, String> {
    let mut m = Mesh::default();
    let mut corners: Vec<[f64; 3]> = Vec::new();
    let mut in_facet = false;
    let mut facet_line = 0;
    let mut ended = false;
    for (ln, line) in text.lines().enumerate() {
        let mut w = line.split_whitespace();
        match w.next() {
            Some("facet") => {
                if in_facet {
                    return Err(format!(
                        "line {}: `facet` before the previous facet's `endfacet`; the file is corrupt",
                        ln + 1
                    ));
                }
                in_facet = true;
                facet_line = ln + 1;
                corners.clear();
            }
            Some("vertex") => {
                let xs: Vec<&str> = w.collect();
                let parsed: Result<Vec<f64>, _> = xs.iter().map(|s| s.parse::<f64>()).collect();
                match parsed {
                    Ok(v) if v.len() == 3 => corners.push([v[0], v[1], v[2]]),
                    _ => {
                        return Err(format!(
                            "line {}: `vertex` needs 3 numbers, found `{}`",
                            ln + 1,
                            xs.join(" ")
                        ));
                    }
                }
            }
            Some("endfacet") => {
                if corners.len() != 3 {
                    return Err(format!(
                        "facet at line {facet_line} has {} vertices, STL needs 3",
                        corners.len()
                    ));
                }
                let i = m.vertices.len() as u32;
                m.vertices.extend_from_slice(&corners);
                m.faces.push([i, i + 1, i + 2]);
                in_facet = false;
            }
            Some("endsolid") => ended = true,
            _ => {}
        }
    }
    if in_facet {
        return Err(format!(
            "truncated ASCII STL: the facet at line {facet_line} never ends; the file was cut off, export it again"
        ));
    }
    if m.faces.is_empty() {
        return Err("ASCII STL with no facets (empty mesh); export the object's geometry".into());
    }
    if !ended {
        return Err(
            "truncated ASCII STL: no `endsolid` line; the file was cut off, export it again".into(),
        );
    }
    Ok(m)
}

/// Binary STL bytes of `m` (for tests and export), little-endian f32.
pub fn write_binary_stl(m: &Mesh) -> Vec<u8> {
    let mut out = vec![0u8; 80];
    out.extend_from_slice(&(m.faces.len() as u32).to_le_bytes());
    for f in 0..m.faces.len() {
        out.extend_from_slice(&[0u8; 12]);
        for v in m.tri(f) {
            for x in v {
                out.extend_from_slice(&(x as f32).to_le_bytes());
            }
        }
        out.extend_from_slice(&[0u8; 2]);
    }
    out
}

/// ASCII STL text of `m`.
pub fn write_ascii_stl(m: &Mesh, name: &str) -> String {
    let mut s = format!("solid {name}\n");
    for f in 0..m.faces.len() {
        s.push_str("  facet normal 0 0 0\n    outer loop\n");
        for v in m.tri(f) {
            s.push_str(&format!("      vertex {} {} {}\n", v[0], v[1], v[2]));
        }
        s.push_str("    endloop\n  endfacet\n");
    }
    s.push_str(&format!("endsolid {name}\n"));
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tessellate::box_mesh;

    #[test]
    fn binary_and_ascii_round_trip_twelve_triangles() {
        let b = box_mesh([0.5, 0.5, 0.5]);
        assert_eq!(parse_stl(&write_binary_stl(&b)).unwrap().faces.len(), 12);
        assert_eq!(
            parse_stl(write_ascii_stl(&b, "cube").as_bytes())
                .unwrap()
                .faces
                .len(),
            12
        );
    }

    #[test]
    fn truncated_files_say_so() {
        let b = box_mesh([0.5, 0.5, 0.5]);
        let bin = write_binary_stl(&b);
        let e = parse_stl(&bin[..bin.len() - 7]).unwrap_err().to_string();
        assert!(e.contains("truncated"), "{e}");
        let ascii = write_ascii_stl(&b, "cube");
        let e = parse_stl(&ascii.as_bytes()[..ascii.len() / 2])
            .unwrap_err()
            .to_string();
        assert!(e.contains("truncated"), "{e}");
        assert!(parse_stl(b"").unwrap_err().to_string().contains("empty"));
    }
}
