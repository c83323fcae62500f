//! Size checks of `.npy` / `.npz` files before a reader allocates what their headers claim.
//!
//! A numpy header names the array's shape; a reader that believes it allocates
//! `product(shape) · itemsize` bytes before reading a single value, so a 100-byte file whose
//! header says (10¹¹, 3) aborts the process. [`check_npy`] and [`check_npz`] compare every
//! claimed array size with the bytes the file (or the zip entry) really holds, and refuse the
//! file with a message naming it, the array and both sizes.

use std::io::{Read, Seek, SeekFrom};
use std::path::Path;

use crate::Error;

/// What an `.npy` header says.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct NpyHeader {
    /// Bytes before the data (magic, version, length field, header text).
    pub header_len: u64,
    /// The shape.
    pub shape: Vec<u64>,
    /// Bytes per element.
    pub item_size: u64,
}

impl NpyHeader {
    /// Bytes the data claims (`None` when the product overflows).
    pub fn data_len(&self) -> Option<u64> {
        self.shape
            .iter()
            .try_fold(self.item_size, |acc, &d| acc.checked_mul(d))
    }
}

/// Parse the header at the start of `buf` (at least the whole header must be there); the
/// error says what is wrong with it.
fn parse_header(buf: &[u8]) -> Result<NpyHeader, String> {
    if buf.len() < 10 || &buf[..6] != b"\x93NUMPY" {
        return Err("not an .npy array (no \\x93NUMPY magic)".into());
    }
    let (len_bytes, start) = match buf[6] {
        1 => (2usize, 10usize),
        2 | 3 => (4, 12),
        v => return Err(format!("unsupported .npy version {v}")),
    };
    if buf.len() < start {
        return Err("truncated .npy header".into());
    }
    let hlen = if len_bytes == 2 {
        u16::from_le_bytes([buf[8], buf[9]]) as usize
    } else {
        u32::from_le_bytes([buf[8], buf[9], buf[10], buf[11]]) as usize
    };
    let end = start
        .checked_add(hlen)
        .filter(|&e| e <= buf.len())
        .ok_or("truncated .npy header")?;
    let text = std::str::from_utf8(&buf[start..end]).map_err(|_| "the .npy header is not text")?;
    let descr = quoted_after(text, "'descr'").ok_or("the .npy header has no 'descr'")?;
    let item_size = item_size(&descr)?;
    let shape = shape_after(text).ok_or("the .npy header has no readable 'shape'")?;
    Ok(NpyHeader {
        header_len: end as u64,
        shape,
        item_size,
    })
}

fn quoted_after(text: &str, key: &str) -> Option<String> {
    let rest = &text[text.find(key)? + key.len()..];
    let rest = rest.trim_start().strip_prefix(':')?.trim_start();
    let q = rest.chars().next()?;
    if q != '\'' && q != '"' {
        return None;
    }
    let body = &rest[1..];
    Some(body[..body.find(q)?].to_string())
}

fn item_size(descr: &str) -> Result<u64, String> {
    let t = descr.trim_start_matches(['<', '>', '|', '=']);
    let kind = t.chars().next().ok_or("empty 'descr'")?;
    let n: u64 = t[kind.len_utf8()..]
        .parse()
        .map_err(|_| format!("unsupported dtype '{descr}'"))?;
    Ok(if kind == 'U' { n * 4 } else { n.max(1) })
}

fn shape_after(text: &str) -> Option<Vec<u64>> {
    let rest = &text[text.find("'shape'")? + 7..];
    let rest = rest.trim_start().strip_prefix(':')?.trim_start();
    let body = &rest.strip_prefix('(')?;
    let body = &body[..body.find(')')?];
    body.split(',')
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .map(|s| s.trim_end_matches('L').parse().ok())
        .collect()
}

fn size_error(what: &str, h: &NpyHeader, have: u64) -> String {
    let claim = h
        .data_len()
        .map(|b| format!("{b} bytes"))
        .unwrap_or_else(|| "more bytes than fit in 64 bits".into());
    format!(
        "{what}: the header claims shape {:?} ({claim}) but only {have} bytes of data follow; \
         the file is truncated or its header is damaged: write it again (np.save / np.savez)",
        h.shape
    )
}

/// Check the `.npy` file at `path`: its header parses and the file holds at least the bytes
/// the shape claims. The error is [`Error::Input`] naming the file and the problem
/// ([`Error::detail`] gives the problem alone).
pub fn check_npy(path: &Path) -> crate::Result<()> {
    npy_problem(path).map_err(|msg| Error::input(path, msg))
}

fn npy_problem(path: &Path) -> Result<(), String> {
    let mut f = std::fs::File::open(path).map_err(|e| e.to_string())?;
    let len = f.metadata().map_err(|e| e.to_string())?.len();
    let mut buf = vec![0u8; len.min(65_536) as usize];
    f.read_exact(&mut buf).map_err(|e| e.to_string())?;
    let h = parse_header(&buf)?;
    let have = len.saturating_sub(h.header_len);
    match h.data_len() {
        Some(b) if b <= have => Ok(()),
        _ => Err(size_error("array", &h, have)),
    }
}

fn u16_at(b: &[u8], i: usize) -> Option<u64> {
    Some(u16::from_le_bytes(b.get(i..i + 2)?.try_into().ok()?) as u64)
}

fn u32_at(b: &[u8], i: usize) -> Option<u64> {
    Some(u32::from_le_bytes(b.get(i..i + 4)?.try_into().ok()?) as u64)
}

/// Check every stored (uncompressed, as `np.savez` writes) `.npy` entry of the `.npz` at
/// `path` the same way: each header's claimed size fits in the entry's bytes. Entries of
/// other compression methods are left to the reader (which refuses them). The error is
/// [`Error::Input`] naming the file, the entry and the problem.
pub fn check_npz(path: &Path) -> crate::Result<()> {
    npz_problem(path).map_err(|msg| Error::input(path, msg))
}

fn npz_problem(path: &Path) -> Result<(), String> {
    let mut f = std::fs::File::open(path).map_err(|e| e.to_string())?;
    let len = f.metadata().map_err(|e| e.to_string())?.len();
    // End of central directory: 22 bytes + a comment of up to 65535 bytes.
    let tail_len = len.min(22 + 65_535);
    let mut tail = vec![0u8; tail_len as usize];
    f.seek(SeekFrom::Start(len - tail_len))
        .map_err(|e| e.to_string())?;
    f.read_exact(&mut tail).map_err(|e| e.to_string())?;
    let eocd = (0..tail.len().saturating_sub(21))
        .rev()
        .find(|&i| tail[i..i + 4] == [0x50, 0x4b, 0x05, 0x06])
        .ok_or("not a zip archive (no end of central directory); write it with np.savez")?;
    let entries = u16_at(&tail, eocd + 10).ok_or("damaged zip directory")?;
    let cd_size = u32_at(&tail, eocd + 12).ok_or("damaged zip directory")?;
    let cd_off = u32_at(&tail, eocd + 16).ok_or("damaged zip directory")?;
    if cd_off == 0xFFFF_FFFF || cd_size == 0xFFFF_FFFF {
        // zip64: larger than any cloud or shard this project writes; the reader checks it.
        return Ok(());
    }
    if cd_off.checked_add(cd_size).is_none_or(|e| e > len) {
        return Err("damaged zip directory (points past the end of the file)".into());
    }
    let mut cd = vec![0u8; cd_size as usize];
    f.seek(SeekFrom::Start(cd_off)).map_err(|e| e.to_string())?;
    f.read_exact(&mut cd).map_err(|e| e.to_string())?;
    let mut i = 0usize;
    for _ in 0..entries {
        if cd.get(i..i + 4) != Some(&[0x50, 0x4b, 0x01, 0x02]) {
            return Err("damaged zip directory entry".into());
        }
        let bad = || "damaged zip directory entry".to_string();
        let method = u16_at(&cd, i + 10).ok_or_else(bad)?;
        let csize = u32_at(&cd, i + 20).ok_or_else(bad)?;
        let name_len = u16_at(&cd, i + 28).ok_or_else(bad)? as usize;
        let extra_len = u16_at(&cd, i + 30).ok_or_else(bad)? as usize;
        let comment_len = u16_at(&cd, i + 32).ok_or_else(bad)? as usize;
        let local = u32_at(&cd, i + 42).ok_or_else(bad)?;
        let name = String::from_utf8_lossy(cd.get(i + 46..i + 46 + name_len).ok_or_else(bad)?)
            .into_owned();
        i += 46 + name_len + extra_len + comment_len;
        if method != 0 || csize == 0xFFFF_FFFF {
            continue;
        }
        let mut lh = [0u8; 30];
        f.seek(SeekFrom::Start(local)).map_err(|e| e.to_string())?;
        f.read_exact(&mut lh)
            .map_err(|_| format!("entry `{name}`: truncated zip entry"))?;
        let data = local + 30 + u16_at(&lh, 26).unwrap_or(0) + u16_at(&lh, 28).unwrap_or(0);
        if data.checked_add(csize).is_none_or(|e| e > len) {
            return Err(format!(
                "entry `{name}`: its {csize} bytes run past the end of the file (truncated)"
            ));
        }
        let mut head = vec![0u8; csize.min(65_536) as usize];
        f.seek(SeekFrom::Start(data)).map_err(|e| e.to_string())?;
        f.read_exact(&mut head).map_err(|e| e.to_string())?;
        let h = parse_header(&head).map_err(|e| format!("entry `{name}`: {e}"))?;
        let have = csize.saturating_sub(h.header_len);
        if h.data_len().is_none_or(|b| b > have) {
            return Err(size_error(&format!("entry `{name}`"), &h, have));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn npy(shape: &str, data: usize) -> Vec<u8> {
        let mut text = format!("{{'descr': '<f4', 'fortran_order': False, 'shape': {shape}, }}");
        while (10 + text.len() + 1) % 64 != 0 {
            text.push(' ');
        }
        text.push('\n');
        let mut b = b"\x93NUMPY\x01\x00".to_vec();
        b.extend((text.len() as u16).to_le_bytes());
        b.extend(text.as_bytes());
        b.extend(vec![0u8; data]);
        b
    }

    #[test]
    fn a_header_claiming_more_than_the_file_holds_is_refused() {
        let dir = std::env::temp_dir().join(format!("npy_guard_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("ok.npy");
        std::fs::write(&p, npy("(2, 3)", 24)).unwrap();
        check_npy(&p).unwrap();
        std::fs::write(&p, npy("(100000000000, 3)", 24)).unwrap();
        let e = check_npy(&p).unwrap_err().to_string();
        assert!(
            e.contains("ok.npy") && e.contains("100000000000") && e.contains("24 bytes"),
            "{e}"
        );
        std::fs::write(&p, npy("(18446744073709551615, 3)", 24)).unwrap();
        assert!(check_npy(&p).unwrap_err().detail().contains("64 bits"));
        std::fs::write(&p, b"not numpy").unwrap();
        assert!(check_npy(&p).unwrap_err().detail().contains("magic"));
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn headers_parse() {
        let h = parse_header(&npy("(7,)", 0)).unwrap();
        // The 57-byte dict + newline does not fit 64 - 10 bytes: padded to 128 (NPY 1.0 aligns to 64).
        assert_eq!((h.shape, h.item_size, h.header_len), (vec![7], 4, 128));
        assert_eq!(parse_header(&npy("()", 0)).unwrap().data_len(), Some(4));
    }
}
