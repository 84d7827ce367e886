//! Translation animations to paths: each sampler's keyframes as the curve it interpolates.

use super::*;
use crate::bezier::Bezier;
use crate::io::Error;
use crate::path::{CurveKind, CurveSource, Path, Segment, Subpath};
use glam::{DMat4, DVec3};
use gltf_json as json;
use json::accessor::Type;
use json::animation::{Interpolation, Property};
use json::validation::Checked;
use serde_json::Value;

impl Reader<'_> {
    pub(super) fn animations(&mut self) -> Result<(), Error> {
        let root = self.root;
        let parent = self.parents()?;
        let world = self.world_matrices(&parent)?;
        for (a, anim) in root.animations.iter().enumerate() {
            for c in 0..anim.channels.len() {
                match self.channel(a, c, &parent, &world) {
                    // Lenient: a channel that breaks a rule is passed over, the others read.
                    Err(Error::Invalid { json_path, message }) if !self.opts.strict => {
                        self.warn(format!(
                            "{json_path}: {message}; animations[{a}].channels[{c}] passed over"
                        ));
                    }
                    r => r?,
                }
            }
        }
        Ok(())
    }

    /// One animation channel (`animations[a].channels[c]`): a translation path, or
    /// nothing for other targets and single keys.
    pub(super) fn channel(
        &mut self,
        a: usize,
        c: usize,
        parent: &[Option<usize>],
        world: &[DMat4],
    ) -> Result<(), Error> {
        let root = self.root;
        let anim = &root.animations[a];
        let ch = &anim.channels[c];
        let cjp = format!("animations[{a}].channels[{c}]");
        let Checked::Valid(prop) = ch.target.path else {
            return Err(invalid(format!("{cjp}.target.path"), "invalid path"));
        };
        if prop != Property::Translation {
            let skipped = self
                .skipped_channels
                .entry(format!("{prop:?}"))
                .or_insert(0);
            *skipped += 1;
            return Ok(());
        }
        let s = ch.sampler.value();
        let sjp = format!("animations[{a}].samplers[{s}]");
        let Some(sampler) = anim.samplers.get(s) else {
            return Err(invalid(
                format!("{cjp}.sampler"),
                format!("no sampler {s} in this animation"),
            ));
        };
        let Checked::Valid(interp) = sampler.interpolation else {
            return Err(invalid(
                format!("{sjp}.interpolation"),
                "invalid interpolation",
            ));
        };
        let (times, _) = self.floats(
            sampler.input.value(),
            &[Type::Scalar],
            &format!("{sjp}.input"),
        )?;
        let (values, _) = self.floats(
            sampler.output.value(),
            &[Type::Vec3],
            &format!("{sjp}.output"),
        )?;
        if let Some(k) = (1..times.len()).find(|&k| !(times[k] > times[k - 1])) {
            return Err(invalid(
                format!("{sjp}.input"),
                format!(
                    "key times must increase strictly: key {k} is {} after {}",
                    times[k],
                    times[k - 1]
                ),
            ));
        }
        let keys = times.len();
        let per_key = if interp == Interpolation::CubicSpline {
            3
        } else {
            1
        };
        if values.len() / 3 != per_key * keys {
            return Err(invalid(
                format!("{sjp}.output"),
                format!(
                    "{} values for {keys} keys; {interp:?} needs {}",
                    values.len() / 3,
                    per_key * keys
                ),
            ));
        }
        let node_index = ch.target.node.value();
        if keys < 2 {
            self.warn(format!(
                "{cjp}: a single key is a point, not a path; passed over"
            ));
            return Ok(());
        }
        let to_world = parent[node_index].map_or(DMat4::IDENTITY, |p| world[p]);
        let v = |k: usize| {
            to_world.transform_point3(DVec3::new(
                values[3 * k],
                values[3 * k + 1],
                values[3 * k + 2],
            ))
        };
        let tv = |k: usize| {
            to_world.transform_vector3(DVec3::new(
                values[3 * k],
                values[3 * k + 1],
                values[3 * k + 2],
            ))
        };
        let mut segments = Vec::with_capacity(keys - 1);
        let extras = batten_extras(&root.nodes[node_index].extras);
        let degrees: Vec<u64> = extras
            .as_ref()
            .and_then(|e| e.get("degrees"))
            .and_then(|d| serde_json::from_value(d.clone()).ok())
            .filter(|d: &Vec<u64>| d.len() == keys - 1)
            .unwrap_or_default();
        for k in 0..keys - 1 {
            let seg = match interp {
                Interpolation::CubicSpline => {
                    let td = times[k + 1] - times[k];
                    // (in-tangent, value, out-tangent) per key; b_k = 3 (P1 - P0) / t_d.
                    let p0 = v(3 * k + 1);
                    let p3 = v(3 * (k + 1) + 1);
                    let p1 = p0 + tv(3 * k + 2) * (td / 3.0);
                    let p2 = p3 - tv(3 * (k + 1)) * (td / 3.0);
                    match degrees.get(k) {
                        Some(1) => Segment::Line([p0, p3]),
                        Some(2) => Segment::Bezier(
                            Bezier::new(vec![p0, (p1 * 3.0 - p0) * 0.5, p3]).map_err(|source| {
                                Error::Curve {
                                    place: sjp.clone(),
                                    source,
                                }
                            })?,
                        ),
                        _ => Segment::Bezier(Bezier::new(vec![p0, p1, p2, p3]).map_err(
                            |source| Error::Curve {
                                place: sjp.clone(),
                                source,
                            },
                        )?),
                    }
                }
                _ => Segment::Line([v(k), v(k + 1)]),
            };
            segments.push(seg);
        }
        if interp == Interpolation::Step {
            self.warn(format!(
                "{cjp}: STEP interpolation jumps from key to key; read as the polyline through its keys"
            ));
        }
        let mut times: Vec<f64> = times.to_vec();
        if let Some(list) = extras.as_ref().and_then(|e| e.get("bsplines")) {
            self.restore_bsplines(list, &to_world, &mut segments, &mut times, &sjp);
        }
        let closed = extras
            .as_ref()
            .and_then(|e| e.get("closed"))
            .and_then(Value::as_bool)
            .unwrap_or(false);
        let uniform = extras
            .as_ref()
            .and_then(|e| e.get("uniform"))
            .and_then(Value::as_bool)
            .unwrap_or(false);
        let offset = extras
            .as_ref()
            .and_then(|e| e.get("time_offset"))
            .and_then(Value::as_f64)
            .unwrap_or(0.0);
        let mut sub = Subpath::new(segments, closed);
        if !uniform {
            let knots: Vec<f64> = times.iter().map(|t| t + offset).collect();
            sub.set_knots(Some(knots)).map_err(|source| Error::Curve {
                place: format!("{sjp}.input"),
                source,
            })?;
        }
        if self.regroup(&extras, vec![sub.clone()]) {
            return Ok(());
        }
        let mut path = Path::new(vec![sub]);
        let node_name = root.nodes[node_index].name.as_deref();
        path.name = batten_name(&extras).or_else(|| match (anim.name.as_deref(), node_name) {
            (Some(a), Some(n)) => Some(format!("{a}/{n}")),
            (a, n) => a.or(n).map(str::to_string),
        });
        let kind = if interp == Interpolation::CubicSpline {
            CurveSource {
                kind: CurveKind::Hermite,
                degree: 3,
                rational: false,
            }
        } else {
            POLYLINE
        };
        describe(&mut path, &extras, kind);
        path.metadata.push(("gltf.animation".into(), a.to_string()));
        path.metadata
            .push(("gltf.node".into(), node_index.to_string()));
        path.metadata.push((
            "gltf.interpolation".into(),
            format!("{interp:?}").to_uppercase(),
        ));
        self.push_path(&extras, path);
        Ok(())
    }
}
