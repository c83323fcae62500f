//! Wavefront OBJ reader (`v` and `f` records; polygons fanned into triangles, negative and
//! `v/vt/vn` indices accepted); errors give the line number.

use crate::error::ObjectError;
use crate::mesh::Mesh;

/// Parse OBJ `text`; the error ([`ObjectError::Parse`]) says what is wrong, on which line,
/// and how to fix it.
pub fn parse_obj(text: &str) -> Result<Mesh, ObjectError> {
    obj_mesh(text).map_err(ObjectError::Parse)
}

fn obj_mesh(text: &str) -> Result<Mesh, String> {
    // A UTF-8 byte-order mark (some Windows exporters write one) is not part of the first record.
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut m = Mesh::default();
    let mut polys: Vec<(usize, Vec<i64>)> = Vec::new();
    for (ln, line) in text.lines().enumerate() {
        let line = line.split('#').next().unwrap_or("");
        let mut w = line.split_whitespace();
        match w.next() {
            Some("v") => {
                let xs: Vec<&str> = w.collect();
                let parsed: Result<Vec<f64>, _> =
                    xs.iter().take(3).map(|s| s.parse::<f64>()).collect();
                match parsed {
                    Ok(v) if v.len() == 3 => m.vertices.push([v[0], v[1], v[2]]),
                    _ => {
                        return Err(format!(
                            "line {}: vertex needs 3 numbers, found `{}`; the file is corrupt or cut off, export it again",
                            ln + 1,
                            xs.join(" ")
                        ));
                    }
                }
            }
            Some("f") => {
                let mut idx = Vec::new();
                for tok in w {
                    let first = tok.split('/').next().unwrap_or("");
                    let i: i64 = first.parse().map_err(|_| {
                        format!("line {}: face index `{tok}` is not an integer", ln + 1)
                    })?;
                    idx.push(i);
                }
                if idx.len() < 3 {
                    return Err(format!(
                        "line {}: a face needs at least 3 vertices, found {}",
                        ln + 1,
                        idx.len()
                    ));
                }
                polys.push((ln + 1, idx));
            }
            _ => {}
        }
    }
    if m.vertices.is_empty() && polys.is_empty() {
        return Err("no vertices and no faces (empty file); export the mesh again as OBJ".into());
    }
    if polys.is_empty() {
        return Err(format!(
            "{} vertices but no faces (`f` lines); export the mesh with faces, not as a point cloud",
            m.vertices.len()
        ));
    }
    let n = m.vertices.len() as i64;
    for (ln, idx) in polys {
        let mut resolved = Vec::with_capacity(idx.len());
        for i in idx {
            // OBJ indices are 1-based; negative ones count back from the last vertex.
            let r = if i > 0 { i - 1 } else { n + i };
            if i == 0 || r < 0 || r >= n {
                return Err(format!(
                    "line {ln}: face refers to vertex {i} but only {n} vertices precede it; the file is truncated or corrupt"
                ));
            }
            resolved.push(r as u32);
        }
        for k in 1..resolved.len() - 1 {
            m.faces.push([resolved[0], resolved[k], resolved[k + 1]]);
        }
    }
    Ok(m)
}

/// OBJ text of `m` (1-based indices).
pub fn write_obj(m: &Mesh) -> String {
    let mut s = String::new();
    for v in &m.vertices {
        s.push_str(&format!("v {} {} {}\n", v[0], v[1], v[2]));
    }
    for f in &m.faces {
        s.push_str(&format!("f {} {} {}\n", f[0] + 1, f[1] + 1, f[2] + 1));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quads_slashes_and_negative_indices_parse() {
        let text = "# quad\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvn 0 0 1\nf 1/1/1 2/2/1 3//1 -1\n";
        let m = parse_obj(text).unwrap();
        assert_eq!(m.faces, vec![[0, 1, 2], [0, 2, 3]]);
    }

    #[test]
    fn out_of_range_index_and_bad_vertex_are_errors_with_line_numbers() {
        let e = parse_obj("v 0 0 0\nv 1 0 0\nf 1 2 3\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("line 3"), "{e}");
        let e = parse_obj("v 0 0\n").unwrap_err().to_string();
        assert!(e.contains("line 1"), "{e}");
        assert!(parse_obj("").unwrap_err().to_string().contains("empty"));
    }
}
