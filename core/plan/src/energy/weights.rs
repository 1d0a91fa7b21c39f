//! The weights file of a concept network: a small JSON header and little-endian f32 data.
//!
//! Layout: the 8 bytes `SREMNET1`, a little-endian u32 header length, the header (UTF-8 JSON
//! `{"arch": ..., "config": {...}, "tensors": [{"name", "shape"}, ...]}`), then every tensor's
//! values in header order, row-major, as little-endian f32. Core reads and writes bytes only.

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

const MAGIC: &[u8; 8] = b"SREMNET1";
const WHAT: &str = "network weights";

/// One named tensor.
#[derive(Debug, Clone, PartialEq)]
pub struct NamedTensor {
    /// The tensor's name in the network.
    pub name: String,
    /// Its dimensions.
    pub shape: Vec<usize>,
    /// Its values, row-major.
    pub values: Vec<f32>,
}

/// A whole weights file.
#[derive(Debug, Clone, PartialEq)]
pub struct NetFile {
    /// "relation-mlp" or "shape-attention".
    pub arch: String,
    /// Architecture settings (widths, heads, ...).
    pub config: serde_json::Value,
    /// The parameters, in the order the architecture reads them.
    pub tensors: Vec<NamedTensor>,
}

#[derive(Serialize, Deserialize)]
struct Header {
    arch: String,
    config: serde_json::Value,
    tensors: Vec<TensorHeader>,
}

#[derive(Serialize, Deserialize)]
struct TensorHeader {
    name: String,
    shape: Vec<usize>,
}

impl NetFile {
    /// The file's bytes, as `srem train` writes them.
    pub fn to_bytes(&self) -> Vec<u8> {
        let header = Header {
            arch: self.arch.clone(),
            config: self.config.clone(),
            tensors: self
                .tensors
                .iter()
                .map(|t| TensorHeader {
                    name: t.name.clone(),
                    shape: t.shape.clone(),
                })
                .collect(),
        };
        let header = serde_json::to_vec(&header).unwrap_or_default();
        let n_values: usize = self.tensors.iter().map(|t| t.values.len()).sum();
        let mut out = Vec::with_capacity(12 + header.len() + 4 * n_values);
        out.extend_from_slice(MAGIC);
        out.extend_from_slice(&(header.len() as u32).to_le_bytes());
        out.extend_from_slice(&header);
        for t in &self.tensors {
            for v in &t.values {
                out.extend_from_slice(&v.to_le_bytes());
            }
        }
        out
    }

    /// Reads a weights file, checking its header and every tensor's length.
    pub fn from_bytes(bytes: &[u8]) -> Result<NetFile> {
        let bad = |message: String| Error::Field {
            what: WHAT.into(),
            field: "(file)".into(),
            message,
        };
        if bytes.len() < 12 || &bytes[..8] != MAGIC {
            return Err(bad("not a weights file: it does not start with SREMNET1".into()));
        }
        let header_len = u32::from_le_bytes([bytes[8], bytes[9], bytes[10], bytes[11]]) as usize;
        let body_start = 12usize.checked_add(header_len).filter(|&e| e <= bytes.len());
        let Some(body_start) = body_start else {
            return Err(bad(format!(
                "header of {header_len} bytes runs past the end of the file"
            )));
        };
        let header: Header = serde_json::from_slice(&bytes[12..body_start]).map_err(|e| Error::json(WHAT, &e))?;
        let mut offset = body_start;
        let mut tensors = Vec::with_capacity(header.tensors.len());
        for t in header.tensors {
            // Checked: a header may name shapes whose size overflows.
            let end = t
                .shape
                .iter()
                .try_fold(4usize, |bytes, &d| bytes.checked_mul(d))
                .and_then(|n_bytes| offset.checked_add(n_bytes))
                .filter(|&end| end <= bytes.len());
            let Some(end) = end else {
                return Err(bad(format!("tensor {:?} runs past the end of the file", t.name)));
            };
            let values = bytes[offset..end]
                .chunks_exact(4)
                .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
                .collect::<Vec<_>>();
            if values.iter().any(|v| !v.is_finite()) {
                return Err(bad(format!("tensor {:?} holds a value that is not finite", t.name)));
            }
            offset = end;
            tensors.push(NamedTensor {
                name: t.name,
                shape: t.shape,
                values,
            });
        }
        if offset != bytes.len() {
            return Err(bad(format!(
                "{} bytes of trailing data after the last tensor",
                bytes.len() - offset
            )));
        }
        Ok(NetFile {
            arch: header.arch,
            config: header.config,
            tensors,
        })
    }

    /// Takes the next tensor, checking its name and shape.
    pub fn take(&self, index: &mut usize, name: &str, shape: &[usize]) -> Result<Vec<f32>> {
        let t = self.tensors.get(*index).ok_or_else(|| Error::Field {
            what: WHAT.into(),
            field: name.into(),
            message: "missing tensor".into(),
        })?;
        if t.name != name || t.shape != shape {
            return Err(Error::Field {
                what: WHAT.into(),
                field: name.into(),
                message: format!(
                    "expected tensor {name:?} of shape {shape:?}, found {:?} of shape {:?}",
                    t.name, t.shape
                ),
            });
        }
        *index += 1;
        Ok(t.values.clone())
    }
}
