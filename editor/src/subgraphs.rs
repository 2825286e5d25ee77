//! The editor's subgraph actions (spec section 10): "Convert selection to subgraph" writes the
//! selected nodes as a subgraph file beside the material and puts one node using it in their
//! place (one undo step; `matgraph_graph::edit::extract`); "Open subgraph" finds a subgraph
//! node's file, which the app opens in a window of its own.

use crate::session::Session;
use matgraph_graph::edit::extract;
use std::path::{Path, PathBuf};

/// The folder, beside the material, that converted subgraphs are written to.
pub const LIBRARY: &str = "lib";

impl Session {
    /// Converts `selection` into a new subgraph file (`lib/<first node>.json`, a free name,
    /// never over an existing file) and replaces it by one node using it. Refused (the status
    /// says why, the document is unchanged) for an unsaved material, a selection holding an
    /// output node or one that would read itself, or a material that does not compile.
    pub fn convert_to_subgraph(&mut self, selection: &[String]) -> Result<PathBuf, String> {
        let result = self.try_convert(selection);
        self.status = match &result {
            Ok(path) => format!(
                "converted {} node{} into {}",
                selection.len(),
                if selection.len() == 1 { "" } else { "s" },
                path.display()
            ),
            Err(why) => format!("cannot convert to a subgraph: {why}"),
        };
        result
    }

    fn try_convert(&mut self, selection: &[String]) -> Result<PathBuf, String> {
        let Some(file) = self.path.clone() else {
            return Err("save the material first: the subgraph file is written beside it".into());
        };
        let folder = file.parent().unwrap_or(Path::new("")).to_path_buf();
        let (material, diags) = self.doc().compile();
        let Some(material) = material else {
            let n = diags.errors().count();
            return Err(format!(
                "the material has {n} error{}: the types of the wires that cross the selection are needed",
                if n == 1 { "" } else { "s" }
            ));
        };
        let stem = selection.first().map_or("subgraph", String::as_str);
        let name = free_name(&folder.join(LIBRARY), stem);
        let graph = format!("{LIBRARY}/{name}");
        let e = extract::extract(self.doc(), &material, selection, &graph).map_err(|e| e.0)?;
        let path = folder.join(&graph);
        std::fs::create_dir_all(folder.join(LIBRARY))
            .map_err(|e| format!("cannot create {}: {e}", folder.join(LIBRARY).display()))?;
        matgraph_codegen::fs::write_atomic(&path, e.subgraph.as_bytes())
            .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
        if let Err(err) = extract::apply(&mut self.edit, &e) {
            // The document is as it was; the file written for it goes too.
            let _ = std::fs::remove_file(&path);
            return Err(err.0);
        }
        self.recheck();
        Ok(path)
    }

    /// Opens subgraph node `node`'s file in another editor window (`matgraph edit FILE`, a
    /// process of its own); the status says what happened.
    pub fn open_subgraph_window(&mut self, node: &str) {
        let Some(path) = self.subgraph_file(node) else {
            self.status = format!("`{node}` is not a subgraph node");
            return;
        };
        if !path.is_file() {
            self.status = format!("cannot open {}: no such file", path.display());
            return;
        }
        let spawned = std::env::current_exe().and_then(|exe| {
            std::process::Command::new(exe)
                .arg("edit")
                .arg(&path)
                .spawn()
        });
        self.status = match spawned {
            Ok(_) => format!("opened {} in a new window", path.display()),
            Err(e) => format!("cannot open {}: {e}", path.display()),
        };
    }

    /// The file of subgraph node `node`, when it is one and names a file.
    pub fn subgraph_file(&self, node: &str) -> Option<PathBuf> {
        let n = self.doc().node(node)?;
        if n.op() != Some(matgraph_graph::catalog::subgraph::OP) {
            return None;
        }
        let graph = n
            .setting(matgraph_graph::catalog::subgraph::GRAPH)?
            .as_str()?;
        let folder = self
            .path
            .as_deref()
            .and_then(Path::parent)
            .unwrap_or(Path::new(""));
        Some(folder.join(graph))
    }
}

/// `stem.json` in `dir`, or `stem_2.json`, ... : the first name no file has.
fn free_name(dir: &Path, stem: &str) -> String {
    let stem = matgraph_graph::ident::to_identifier(stem);
    std::iter::once(format!("{stem}.json"))
        .chain((2..).map(|k| format!("{stem}_{k}.json")))
        .find(|n| !dir.join(n).exists())
        .expect("a free name")
}
