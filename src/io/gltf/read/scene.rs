//! The node hierarchy and meshes: world matrices, what is drawn, line primitives to paths.

use super::*;
use crate::io::Error;
use crate::path::{Path, Segment, Subpath};
use glam::{DMat4, DQuat, DVec3};
use gltf_json as json;
use json::accessor::Type;
use json::mesh::{Mode, Semantic};
use json::validation::Checked;
use serde_json::Value;

impl Reader<'_> {
    pub(super) fn local_matrix(node: &json::scene::Node) -> DMat4 {
        if let Some(m) = node.matrix {
            DMat4::from_cols_array(&m.map(|x| x as f64))
        } else {
            let t = node.translation.unwrap_or([0.0; 3]).map(|x| x as f64);
            let r = node
                .rotation
                .map_or([0.0, 0.0, 0.0, 1.0], |q| q.0)
                .map(|x| x as f64);
            let s = node.scale.unwrap_or([1.0; 3]).map(|x| x as f64);
            DMat4::from_scale_rotation_translation(
                DVec3::from(s),
                DQuat::from_array(r).normalize(),
                DVec3::from(t),
            )
        }
    }

    /// Parent of every node, checking that no node has two parents.
    pub(super) fn parents(&self) -> Result<Vec<Option<usize>>, Error> {
        let mut parent = vec![None; self.root.nodes.len()];
        for (i, n) in self.root.nodes.iter().enumerate() {
            for (k, c) in n.children.iter().flatten().enumerate() {
                let c = c.value();
                if parent[c].is_some() || c == i {
                    return Err(invalid(
                        format!("nodes[{i}].children[{k}]"),
                        format!(
                            "node {c} already has a parent: the node hierarchy must be a forest"
                        ),
                    ));
                }
                parent[c] = Some(i);
            }
        }
        Ok(parent)
    }

    /// The world matrix of every node (static pose), failing on a cycle.
    pub(super) fn world_matrices(&self, parent: &[Option<usize>]) -> Result<Vec<DMat4>, Error> {
        let n = parent.len();
        let mut world: Vec<Option<DMat4>> = vec![None; n];
        for start in 0..n {
            let mut chain = vec![start];
            let mut cur = start;
            while let Some(p) = parent[cur] {
                if world[p].is_some() {
                    break;
                }
                if chain.len() > n {
                    return Err(invalid(
                        format!("nodes[{start}]"),
                        "the node hierarchy has a cycle",
                    ));
                }
                chain.push(p);
                cur = p;
            }
            for &c in chain.iter().rev() {
                if world[c].is_none() {
                    let base = parent[c].and_then(|p| world[p]).unwrap_or(DMat4::IDENTITY);
                    world[c] = Some(base * Self::local_matrix(&self.root.nodes[c]));
                }
            }
        }
        Ok(world
            .into_iter()
            .map(|m| m.unwrap_or(DMat4::IDENTITY))
            .collect())
    }

    /// The nodes drawn: those of the default scene (or the first), or every root node when
    /// there is no scene.
    pub(super) fn drawn_nodes(&self, parent: &[Option<usize>]) -> Vec<usize> {
        let roots: Vec<usize> = match self.root.scene.map(|s| s.value()).or((!self
            .root
            .scenes
            .is_empty())
        .then_some(0))
        {
            Some(s) => self.root.scenes[s]
                .nodes
                .iter()
                .map(|n| n.value())
                .collect(),
            None => (0..parent.len()).filter(|&i| parent[i].is_none()).collect(),
        };
        let mut out = Vec::new();
        let mut seen = vec![false; parent.len()];
        let mut stack: Vec<usize> = roots.into_iter().rev().collect();
        while let Some(n) = stack.pop() {
            if std::mem::replace(&mut seen[n], true) {
                continue;
            }
            out.push(n);
            for c in self.root.nodes[n].children.iter().flatten().rev() {
                stack.push(c.value());
            }
        }
        out
    }

    pub(super) fn meshes(&mut self) -> Result<(), Error> {
        let parent = self.parents()?;
        let world = self.world_matrices(&parent)?;
        for n in self.drawn_nodes(&parent) {
            let node = &self.root.nodes[n];
            let Some(mesh_index) = node.mesh.map(|m| m.value()) else {
                continue;
            };
            let mesh = &self.root.meshes[mesh_index];
            for (p, prim) in mesh.primitives.iter().enumerate() {
                let pjp = format!("meshes[{mesh_index}].primitives[{p}]");
                let Checked::Valid(mode) = prim.mode else {
                    return Err(invalid(format!("{pjp}.mode"), "invalid mode"));
                };
                if !matches!(mode, Mode::Lines | Mode::LineStrip | Mode::LineLoop) {
                    let skipped = self.skipped_modes.entry(format!("{mode:?}")).or_insert(0);
                    *skipped += 1;
                    continue;
                }
                let extras = batten_extras(&prim.extras);
                if !self.opts.previews
                    && extras.as_ref().is_some_and(|e| e.get("preview").is_some())
                {
                    continue;
                }
                match self.line_primitive(n, mesh_index, p, mode, world[n], extras) {
                    // Lenient: a primitive that breaks a rule is passed over.
                    Err(Error::Invalid { json_path, message }) if !self.opts.strict => {
                        self.warn(format!("{json_path}: {message}; {pjp} passed over"));
                    }
                    r => r?,
                }
            }
        }
        Ok(())
    }

    pub(super) fn line_primitive(
        &mut self,
        node_index: usize,
        mesh_index: usize,
        p: usize,
        mode: Mode,
        world: DMat4,
        extras: Option<Value>,
    ) -> Result<(), Error> {
        let root = self.root;
        let prim = &root.meshes[mesh_index].primitives[p];
        let pjp = format!("meshes[{mesh_index}].primitives[{p}]");
        let Some(pos) = prim.attributes.get(&Checked::Valid(Semantic::Positions)) else {
            return Err(invalid(
                format!("{pjp}.attributes"),
                "no POSITION attribute",
            ));
        };
        let (coords, _) = self.floats(
            pos.value(),
            &[Type::Vec3],
            &format!("{pjp}.attributes.POSITION"),
        )?;
        let points: Vec<DVec3> = coords
            .chunks_exact(3)
            .map(|c| world.transform_point3(DVec3::new(c[0], c[1], c[2])))
            .collect();
        let indices: Vec<u32> = match prim.indices {
            Some(i) => {
                let idx = self.indices(i.value())?;
                if let Some((k, &bad)) = idx
                    .iter()
                    .enumerate()
                    .find(|(_, i)| **i as usize >= points.len())
                {
                    return Err(invalid(
                        format!("{pjp}.indices"),
                        format!(
                            "index {k} is {bad}, but POSITION has {} vertices",
                            points.len()
                        ),
                    ));
                }
                idx
            }
            None => (0..points.len() as u32).collect(),
        };
        let need = |n: usize, what: &str| -> Result<(), Error> {
            if indices.len() < n {
                Err(invalid(
                    format!(
                        "{pjp}.{}",
                        if prim.indices.is_some() {
                            "indices"
                        } else {
                            "attributes.POSITION"
                        }
                    ),
                    format!(
                        "{what} needs at least {n} vertices, found {}",
                        indices.len()
                    ),
                ))
            } else {
                Ok(())
            }
        };
        let line = |a: u32, b: u32| Segment::Line([points[a as usize], points[b as usize]]);
        let mut subpaths = Vec::new();
        match mode {
            Mode::LineStrip => {
                need(2, "LINE_STRIP")?;
                let segs = indices.windows(2).map(|w| line(w[0], w[1])).collect();
                subpaths.push(Subpath::new(segs, false));
            }
            Mode::LineLoop => {
                need(2, "LINE_LOOP")?;
                let mut segs: Vec<Segment> = indices.windows(2).map(|w| line(w[0], w[1])).collect();
                segs.push(line(indices[indices.len() - 1], indices[0]));
                subpaths.push(Subpath::new(segs, true));
            }
            _ => {
                need(2, "LINES")?;
                if indices.len() % 2 == 1 {
                    self.warn(format!(
                        "{pjp}: LINES with an odd vertex count; the last vertex is passed over"
                    ));
                }
                // Consecutive pairs that share a vertex (the same position: unindexed LINES
                // repeat it) chain into one polyline; a chain back to its start is closed.
                let at = |i: u32| points[i as usize];
                let mut chain: Vec<u32> = Vec::new();
                let flush = |chain: &mut Vec<u32>, subpaths: &mut Vec<Subpath>| {
                    if chain.len() >= 2 {
                        let closed = chain.len() > 2 && at(chain[0]) == at(chain[chain.len() - 1]);
                        let segs = chain.windows(2).map(|w| line(w[0], w[1])).collect();
                        subpaths.push(Subpath::new(segs, closed));
                    }
                    chain.clear();
                };
                for pair in indices.chunks_exact(2) {
                    let closed_chain =
                        chain.len() > 2 && at(chain[0]) == at(chain[chain.len() - 1]);
                    if chain.last().map(|&l| at(l)) != Some(at(pair[0])) || closed_chain {
                        flush(&mut chain, &mut subpaths);
                        chain.push(pair[0]);
                    }
                    chain.push(pair[1]);
                }
                flush(&mut chain, &mut subpaths);
            }
        }
        // A closed subpath that batten wrote as a LINE_STRIP (it does not end where it
        // starts, or has only two vertices) says so in extras.
        if extras
            .as_ref()
            .and_then(|e| e.get("closed"))
            .and_then(Value::as_bool)
            == Some(true)
        {
            subpaths.iter_mut().for_each(|s| s.closed = true);
        }
        if self.regroup(&extras, subpaths.clone()) {
            return Ok(());
        }
        let node = &root.nodes[node_index];
        let mesh = &root.meshes[mesh_index];
        let mut path = Path::new(subpaths);
        path.name = batten_name(&extras).or_else(|| {
            display_name(
                node.name.as_deref(),
                mesh.name.as_deref(),
                p,
                mesh.primitives.len(),
            )
        });
        describe(&mut path, &extras, POLYLINE);
        path.metadata
            .push(("gltf.node".into(), node_index.to_string()));
        path.metadata
            .push(("gltf.mesh".into(), mesh_index.to_string()));
        self.push_path(&extras, path);
        Ok(())
    }
}
