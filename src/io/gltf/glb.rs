//! The GLB container: a 12-byte header, a JSON chunk and an optional BIN chunk, all
//! little-endian and 4-byte aligned (glTF 2.0 specification, section 4.4 "Binary glTF
//! Layout").
//!
//! Parsed here rather than by the gltf crate: its `Glb::from_slice` subtracts 12 from the
//! header's length without a check, which panics in debug builds on a header claiming fewer
//! than 12 bytes.

use crate::io::Error;

const MAGIC: &[u8; 4] = b"glTF";
const JSON: &[u8; 4] = b"JSON";
pub(crate) const BIN: &[u8; 4] = b"BIN\0";

fn invalid(message: String) -> Error {
    Error::Invalid {
        json_path: String::new(),
        message,
    }
}

fn u32_at(data: &[u8], at: usize) -> Option<u32> {
    let b = data.get(at..at.checked_add(4)?)?;
    Some(u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
}

/// True when the bytes start like a GLB file.
pub(crate) fn is_glb(data: &[u8]) -> bool {
    data.starts_with(MAGIC)
}

/// Splits a GLB file into its JSON text and its BIN chunk (if any).
pub(crate) fn split(data: &[u8]) -> Result<(&[u8], Option<&[u8]>), Error> {
    if data.len() < 12 {
        return Err(invalid(format!(
            "truncated GLB: {} bytes, the header alone takes 12",
            data.len()
        )));
    }
    let version = u32_at(data, 4).unwrap_or(0);
    if version != 2 {
        return Err(invalid(format!(
            "GLB version {version}; only version 2 is glTF 2.0"
        )));
    }
    let length = u32_at(data, 8).unwrap_or(0) as usize;
    if length > data.len() {
        return Err(invalid(format!(
            "truncated GLB: the header says {length} bytes, the file has {}",
            data.len()
        )));
    }
    if length < 20 {
        return Err(invalid(format!(
            "GLB length {length} leaves no room for the JSON chunk header"
        )));
    }
    let data = &data[..length];
    let chunk = |at: usize| -> Result<(&[u8; 4], &[u8], usize), Error> {
        let (Some(len), Some(kind)) = (u32_at(data, at), data.get(at + 4..at + 8)) else {
            return Err(invalid(format!("truncated GLB: chunk header at byte {at}")));
        };
        let start = at + 8;
        let end = start
            .checked_add(len as usize)
            .filter(|&e| e <= data.len())
            .ok_or_else(|| {
                invalid(format!(
                    "truncated GLB: the chunk at byte {at} claims {len} bytes, {} remain",
                    data.len() - start
                ))
            })?;
        let kind: &[u8; 4] = kind.try_into().expect("four bytes");
        Ok((kind, &data[start..end], end))
    };
    let (kind, json, mut next) = chunk(12)?;
    if kind != JSON {
        return Err(invalid(format!(
            "the first GLB chunk must be JSON, found {:?}",
            String::from_utf8_lossy(kind)
        )));
    }
    let mut bin = None;
    // Later chunks: at most one BIN, directly after the JSON; unknown chunks are skipped
    // as the specification asks.
    while next + 8 <= data.len() {
        let (kind, body, end) = chunk(next)?;
        if kind == BIN {
            if bin.is_some() {
                return Err(invalid(format!("a second BIN chunk at byte {next}")));
            }
            bin = Some(body);
        }
        next = end;
    }
    Ok((json, bin))
}

/// The 4-byte boundaries of GLB: how many bytes of padding follow `n` bytes.
pub(crate) fn pad(n: usize) -> usize {
    (4 - n % 4) % 4
}

/// The GLB header and the JSON chunk's header: a file of `total` bytes whose JSON chunk
/// (padded) is `json_len` bytes long.
pub(crate) fn header(total: usize, json_len: usize) -> Result<[u8; 20], Error> {
    let total32 = u32::try_from(total).map_err(|_| {
        invalid(format!(
            "a GLB file holds at most 4 GiB; this one needs {total} bytes"
        ))
    })?;
    let mut h = [0u8; 20];
    h[..4].copy_from_slice(MAGIC);
    h[4..8].copy_from_slice(&2u32.to_le_bytes());
    h[8..12].copy_from_slice(&total32.to_le_bytes());
    h[12..20].copy_from_slice(&chunk_header(json_len, JSON));
    Ok(h)
}

/// A chunk's header: its length (below 4 GiB, as [`header`] checks for the whole file)
/// and its type.
pub(crate) fn chunk_header(len: usize, kind: &[u8; 4]) -> [u8; 8] {
    let mut h = [0u8; 8];
    h[..4].copy_from_slice(&(len as u32).to_le_bytes());
    h[4..].copy_from_slice(kind);
    h
}
