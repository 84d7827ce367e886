//! Buffers, accessors and buffer views: the bytes behind a glTF file's numbers, bounded and
//! checked against their declared sizes.

use super::*;
use crate::io::Error;
use gltf_json as json;
use json::accessor::{ComponentType, Type};
use json::validation::Checked;

impl Reader<'_> {
    /// The bytes of buffer `i`, exactly `byteLength` long.
    pub(super) fn buffer(&mut self, i: usize) -> Result<std::rc::Rc<Vec<u8>>, Error> {
        if let Some(b) = &self.buffers[i] {
            return Ok(b.clone());
        }
        let jp = format!("buffers[{i}]");
        let buf = &self.root.buffers[i];
        let declared = buf.byte_length.0;
        let mut data = match &buf.uri {
            None => {
                if i != 0 {
                    return Err(invalid(
                        jp,
                        "only the first buffer may be the GLB BIN chunk (it has no uri)",
                    ));
                }
                self.bin
                    .ok_or_else(|| invalid(&jp, "no uri and no GLB BIN chunk to stand for it"))?
                    .to_vec()
            }
            Some(uri) if uri.starts_with("data:") => {
                let (head, payload) = uri
                    .split_once(',')
                    .ok_or_else(|| invalid(&jp, "data URI without a comma"))?;
                if !head.ends_with(";base64") {
                    return Err(invalid(&jp, "data URI is not base64-encoded"));
                }
                // Decoded size is at most 3/4 of the text: no allocation beyond the input.
                use base64::Engine;
                base64::engine::general_purpose::STANDARD
                    .decode(payload.trim_end())
                    .map_err(|e| invalid(&jp, format!("data URI: {e}")))?
            }
            Some(uri) => self.external(&jp, uri)?,
        };
        if (data.len() as u64) < declared {
            return Err(invalid(
                format!("{jp}.byteLength"),
                format!("is {declared}, but the data holds {} bytes", data.len()),
            ));
        }
        data.truncate(declared as usize);
        let rc = std::rc::Rc::new(data);
        self.buffers[i] = Some(rc.clone());
        Ok(rc)
    }

    pub(super) fn external(&self, jp: &str, uri: &str) -> Result<Vec<u8>, Error> {
        let Some(dir) = &self.opts.base_dir else {
            return Err(invalid(
                jp,
                format!("external buffer {uri:?} and no directory to look it up in"),
            ));
        };
        let decoded = percent_decode(uri)
            .and_then(|b| String::from_utf8(b).ok())
            .ok_or_else(|| invalid(jp, format!("bad percent-encoding in uri {uri:?}")))?;
        let rel = std::path::Path::new(&decoded);
        // Only plain relative paths below the file's directory: a file from a stranger must
        // not make us read /etc/passwd or ../../secret.
        let plain = rel
            .components()
            .all(|c| matches!(c, std::path::Component::Normal(_)));
        if decoded.contains(':') || !plain {
            return Err(invalid(
                jp,
                format!("uri {uri:?}: only relative paths below the glTF file are read"),
            ));
        }
        read_limited(&dir.join(rel)).map_err(|e| match e {
            Error::Io(io) => invalid(jp, format!("cannot read {uri:?}: {io}")),
            other => other,
        })
    }

    /// Reads accessor `index` as `f64` components, checking its type and every byte range.
    pub(super) fn floats(
        &mut self,
        index: usize,
        want: &[Type],
        jp: &str,
    ) -> Result<(Vec<f64>, usize), Error> {
        let acc = &self.root.accessors[index];
        let ajp = format!("accessors[{index}]");
        let (Checked::Valid(ty), Checked::Valid(ct)) = (&acc.type_, &acc.component_type) else {
            return Err(invalid(ajp, "invalid type or componentType"));
        };
        if !want.contains(ty) {
            return Err(invalid(
                format!("{ajp}.type"),
                format!("is {ty:?}; {jp} needs {want:?}"),
            ));
        }
        let comps = ty.multiplicity();
        let ct = ct.0;
        let normalized = acc.normalized;
        let raw = self.elements(index, comps, ct)?;
        let size = ct.size();
        let mut out = Vec::with_capacity(raw.len() / size);
        for c in raw.chunks_exact(size) {
            let v = match ct {
                ComponentType::F32 => f32::from_le_bytes([c[0], c[1], c[2], c[3]]) as f64,
                ComponentType::U8 if normalized => c[0] as f64 / 255.0,
                ComponentType::I8 if normalized => (c[0] as i8 as f64 / 127.0).max(-1.0),
                ComponentType::U16 if normalized => {
                    u16::from_le_bytes([c[0], c[1]]) as f64 / 65535.0
                }
                ComponentType::I16 if normalized => {
                    (i16::from_le_bytes([c[0], c[1]]) as f64 / 32767.0).max(-1.0)
                }
                ComponentType::U8 => c[0] as f64,
                ComponentType::I8 => c[0] as i8 as f64,
                ComponentType::U16 => u16::from_le_bytes([c[0], c[1]]) as f64,
                ComponentType::I16 => i16::from_le_bytes([c[0], c[1]]) as f64,
                ComponentType::U32 => u32::from_le_bytes([c[0], c[1], c[2], c[3]]) as f64,
            };
            if !v.is_finite() {
                let k = out.len();
                return Err(invalid(
                    ajp,
                    format!(
                        "element {} component {} is {v}: positions and times must be finite",
                        k / comps,
                        k % comps
                    ),
                ));
            }
            out.push(v);
        }
        Ok((out, comps))
    }

    /// Reads accessor `index` as indices (unsigned 8, 16 or 32 bits).
    pub(super) fn indices(&mut self, index: usize) -> Result<Vec<u32>, Error> {
        let acc = &self.root.accessors[index];
        let ajp = format!("accessors[{index}]");
        let (Checked::Valid(ty), Checked::Valid(ct)) = (&acc.type_, &acc.component_type) else {
            return Err(invalid(ajp, "invalid type or componentType"));
        };
        let ct = ct.0;
        if *ty != Type::Scalar
            || !matches!(
                ct,
                ComponentType::U8 | ComponentType::U16 | ComponentType::U32
            )
        {
            return Err(invalid(
                ajp,
                format!("indices must be SCALAR unsigned integers, found {ty:?} {ct:?}"),
            ));
        }
        let raw = self.elements(index, 1, ct)?;
        Ok(match ct {
            ComponentType::U8 => raw.iter().map(|&b| b as u32).collect(),
            ComponentType::U16 => raw
                .chunks_exact(2)
                .map(|c| u16::from_le_bytes([c[0], c[1]]) as u32)
                .collect(),
            _ => raw
                .chunks_exact(4)
                .map(|c| u32::from_le_bytes([c[0], c[1], c[2], c[3]]))
                .collect(),
        })
    }

    /// The bytes of every element of an accessor, tightly packed (stride removed), with
    /// sparse substitutions applied.
    pub(super) fn elements(
        &mut self,
        index: usize,
        comps: usize,
        ct: ComponentType,
    ) -> Result<Vec<u8>, Error> {
        let acc = &self.root.accessors[index];
        let ajp = format!("accessors[{index}]");
        let count = acc.count.0;
        let elem = (comps * ct.size()) as u64;
        if count == 0 {
            return Err(invalid(format!("{ajp}.count"), "is 0; the minimum is 1"));
        }
        let mut out = match acc.buffer_view {
            None => {
                if count.saturating_mul(comps as u64) > MAX_ZERO_FILLED {
                    return Err(invalid(
                        format!("{ajp}.count"),
                        format!(
                            "is {count} with no bufferView: over the limit of {MAX_ZERO_FILLED} zero-filled components"
                        ),
                    ));
                }
                vec![0u8; (count * elem) as usize]
            }
            Some(view) => {
                let offset = acc.byte_offset.map_or(0, |o| o.0);
                self.view_range(view.value(), offset, count, elem, &ajp)?
            }
        };
        if let Some(sparse) = &acc.sparse {
            let sjp = format!("{ajp}.sparse");
            let n = sparse.count.0;
            if n > count {
                return Err(invalid(
                    format!("{sjp}.count"),
                    format!("is {n}, more than the accessor's {count} elements"),
                ));
            }
            let Checked::Valid(ict) = sparse.indices.component_type else {
                return Err(invalid(format!("{sjp}.indices.componentType"), "invalid"));
            };
            let isize_ = ict.0.size() as u64;
            let idx = self.view_range(
                sparse.indices.buffer_view.value(),
                sparse.indices.byte_offset.0,
                n,
                isize_,
                &format!("{sjp}.indices"),
            )?;
            let vals = self.view_range(
                sparse.values.buffer_view.value(),
                sparse.values.byte_offset.0,
                n,
                elem,
                &format!("{sjp}.values"),
            )?;
            let mut last = None;
            for (k, (i, v)) in idx
                .chunks_exact(isize_ as usize)
                .zip(vals.chunks_exact(elem as usize))
                .enumerate()
            {
                let i = match i.len() {
                    1 => i[0] as u64,
                    2 => u16::from_le_bytes([i[0], i[1]]) as u64,
                    _ => u32::from_le_bytes([i[0], i[1], i[2], i[3]]) as u64,
                };
                if i >= count || last.is_some_and(|l| i <= l) {
                    return Err(invalid(
                        format!("{sjp}.indices"),
                        format!(
                            "index {k} is {i}: sparse indices must increase strictly and stay below {count}"
                        ),
                    ));
                }
                last = Some(i);
                let at = (i * elem) as usize;
                out[at..at + elem as usize].copy_from_slice(v);
            }
        }
        Ok(out)
    }

    /// `count` elements of `elem` bytes from buffer view `view`, starting `offset` bytes in,
    /// at the view's stride; every range checked with overflow-free arithmetic.
    pub(super) fn view_range(
        &mut self,
        view: usize,
        offset: u64,
        count: u64,
        elem: u64,
        jp: &str,
    ) -> Result<Vec<u8>, Error> {
        let vjp = format!("bufferViews[{view}]");
        let v = &self.root.buffer_views[view];
        let stride = v.byte_stride.map_or(elem, |s| s.0 as u64);
        if stride < elem {
            return Err(invalid(
                format!("{vjp}.byteStride"),
                format!("is {stride}, less than the {elem}-byte element of {jp}"),
            ));
        }
        let v_off = v.byte_offset.map_or(0, |o| o.0);
        let v_len = v.byte_length.0;
        let buffer_index = v.buffer.value();
        let need = (count - 1)
            .checked_mul(stride)
            .and_then(|x| x.checked_add(elem))
            .and_then(|x| x.checked_add(offset));
        match need {
            Some(n) if n <= v_len => {}
            _ => {
                return Err(invalid(
                    jp,
                    format!(
                        "{count} elements of {elem} bytes at stride {stride} from offset {offset} do not fit in {vjp} ({v_len} bytes)"
                    ),
                ));
            }
        }
        let buf = self.buffer(buffer_index)?;
        let end = v_off.checked_add(v_len).filter(|&e| e <= buf.len() as u64);
        if end.is_none() {
            return Err(invalid(
                vjp,
                format!(
                    "bytes {v_off}..{v_off}+{v_len} lie outside buffers[{buffer_index}] ({} bytes)",
                    buf.len()
                ),
            ));
        }
        let base = (v_off + offset) as usize;
        let (stride, elem) = (stride as usize, elem as usize);
        let mut out = Vec::with_capacity(count as usize * elem);
        for k in 0..count as usize {
            let at = base + k * stride;
            out.extend_from_slice(&buf[at..at + elem]);
        }
        Ok(out)
    }
}
