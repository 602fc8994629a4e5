//! Instrumenting a module of one's own crate from its build script, in the manner of
//! prost-build and cxx-build: one call in `build.rs`, the output in `OUT_DIR` (nothing checked
//! in) or in a folder of the crate (checked in, reviewed as a diff).
//!
//! ```no_run
//! // The `fn main` of build.rs, in a crate that depends on `pylic` and has `pylic-transpiler`
//! // as a build-dependency; the simulator is the module tree rooted at src/sim.rs.
//! pylic_transpiler::Builder::new().compile("src/sim.rs");
//! ```
//!
//! ```text
//! // src/main.rs (or lib.rs): the plain simulator, and its instrumented copy.
//! mod sim;
//! mod sim_traced {
//!     include!(concat!(env!("OUT_DIR"), "/sim.rs"));
//! }
//! ```
//!
//! With `.out_dir("src/traced")` the copy is written to `src/traced/sim.rs` instead, and the
//! crate says `#[path = "traced/sim.rs"] mod sim_traced;`.
//!
//! The copy is one file: the module's `mod child;` declarations are replaced by inline modules
//! holding the instrumented children (`include!` resolves `mod child;` relative to the including
//! file, so a tree of files could not be included). The build script runs before cargo compiles
//! the crate, and is told to run again when any file of the module changes, so every build
//! compiles the module as it is now. Inside the simulator, paths to its own items must be
//! relative (`self::`, `super::`): `crate::sim::..` would name the plain module from the
//! instrumented copy, and is an error. The root file's inner attributes cannot be carried by an
//! `include!`: its inner doc comments are dropped, any other inner attribute is an error (put
//! it on the `mod` item that includes the copy).
//!
//! The whole tree is read before the copy is written, as the crate transpiler reads a crate:
//! every file is first transpiled alone, then one index of what the tree's functions call and
//! record (the transpiler's `reach` module) is built from all of them, and the files with loops
//! are transpiled again with it (when some loop body can be summarised at all). So a loop whose
//! body can be summarised, through what it calls in any file of the tree, skips the iterations
//! a record filter keeps nothing of, as in the crate transpiler ("Skipped iterations" in the
//! FORLOOP docs). Calls out of the tree (into the rest of the crate, or other crates) reach
//! nothing instrumented; a trait impl or a free closure of the tree that may loop without end
//! keeps every loop of the tree traced. Module paths, and so position-based IDs, are as
//! without the index.

use crate::error::{Error, Position};
use crate::file::FirstPass;
use crate::reach::CrateIndex;
use proc_macro2::{TokenStream, TokenTree};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use syn::spanned::Spanned;

/// Instruments a module tree of the current crate into one file (see the module docs).
#[derive(Clone, Debug, Default)]
pub struct Builder {
    out_dir: Option<PathBuf>,
    rerun_if_changed: Option<bool>,
}

/// [`Builder::compile`] with the default settings: instruments the module rooted at `root`
/// into `$OUT_DIR`, failing the build on an error.
pub fn compile(root: impl AsRef<Path>) -> PathBuf {
    Builder::new().compile(root)
}

impl Builder {
    /// A builder writing to `$OUT_DIR`.
    pub fn new() -> Self {
        Self::default()
    }

    /// Write the copy into `dir` (a folder of the crate, checked in) instead of `$OUT_DIR`.
    /// Relative paths are relative to the current directory, which in a build script is the
    /// crate's directory.
    pub fn out_dir(mut self, dir: impl Into<PathBuf>) -> Self {
        self.out_dir = Some(dir.into());
        self
    }

    /// Print `cargo::rerun-if-changed` for every file read (default: when running in a build
    /// script, that is when `OUT_DIR` is set).
    pub fn emit_rerun_if_changed(mut self, yes: bool) -> Self {
        self.rerun_if_changed = Some(yes);
        self
    }

    /// Instruments the module whose file is `root` (`src/sim.rs` or `src/sim/mod.rs`, module
    /// name `sim`) with its child modules into `<out_dir>/<name>.rs`, and returns that path.
    /// The file is written only when its content changes. Every problem of every file is
    /// returned, each with file, line and column.
    pub fn instrument(&self, root: impl AsRef<Path>) -> Result<PathBuf, Error> {
        let root = root.as_ref();
        let name = module_name(root).ok_or_else(|| Error::Manifest {
            file: root.to_path_buf(),
            message: "the module root must be a `.rs` file (for example src/sim.rs)".to_string(),
        })?;
        let out_dir = match &self.out_dir {
            Some(d) => d.clone(),
            None => std::env::var_os("OUT_DIR").map(PathBuf::from).ok_or_else(|| {
                Error::io(
                    Path::new("OUT_DIR"),
                    std::io::Error::other(
                        "not set: Builder writes to OUT_DIR in a build script; elsewhere give it out_dir(..)",
                    ),
                )
            })?,
        };
        let mut state = State {
            module: name.clone(),
            files: Vec::new(),
            labels: BTreeMap::new(),
            errors: Vec::new(),
            nodes: Vec::new(),
        };
        let dir = child_dir(root, None);
        let read = state.read(root, &name, &dir, true);
        if self
            .rerun_if_changed
            .unwrap_or_else(|| std::env::var_os("OUT_DIR").is_some())
        {
            for f in &state.files {
                println!("cargo::rerun-if-changed={}", f.display());
            }
        }
        for (label, places) in &state.labels {
            let (first_file, first) = &places[0];
            for (file, pos) in &places[1..] {
                state.errors.push(Error::source(
                    file,
                    *pos,
                    format!(
                        "label `{label}` is used twice in this module (first at {}:{}:{})",
                        first_file.display(),
                        first.line,
                        first.column
                    ),
                ));
            }
        }
        // Only a tree read without problems is finished: the output is written whole or not.
        let body = match read {
            Some(_) if state.errors.is_empty() => {
                let index = state.index();
                state.finish(&index)
            }
            _ => None,
        };
        Error::collect(state.errors)?;
        let text = body.unwrap_or_default();
        let out = out_dir.join(format!("{name}.rs"));
        if std::fs::read(&out).ok().as_deref() != Some(text.as_bytes()) {
            std::fs::create_dir_all(&out_dir).map_err(|e| Error::io(&out_dir, e))?;
            let tmp = out_dir.join(format!(".{name}.rs.pylic-tmp"));
            std::fs::write(&tmp, &text).map_err(|e| Error::io(&tmp, e))?;
            std::fs::rename(&tmp, &out).map_err(|e| Error::io(&out, e))?;
        }
        Ok(out)
    }

    /// [`Builder::instrument`] for a build script: on an error, prints every problem as
    /// `cargo::error=` (file:line:column) and exits with status 1, so the build fails with the
    /// transpiler's message.
    pub fn compile(&self, root: impl AsRef<Path>) -> PathBuf {
        match self.instrument(root) {
            Ok(p) => p,
            Err(e) => fail_build(&e),
        }
    }
}

/// Prints `e` for cargo (`cargo::error=` lines, and on standard error) and exits with status 1.
pub(crate) fn fail_build(e: &Error) -> ! {
    for e in e.iter() {
        for line in e.to_string().lines() {
            println!("cargo::error={line}");
        }
        eprintln!("error: {e}");
    }
    std::process::exit(1)
}

/// `src/sim.rs` and `src/sim/mod.rs` are module `sim`.
fn module_name(root: &Path) -> Option<String> {
    if root.extension().is_none_or(|x| x != "rs") {
        return None;
    }
    let stem = root.file_stem()?.to_string_lossy().into_owned();
    if stem == "mod" {
        Some(root.parent()?.file_name()?.to_string_lossy().into_owned())
    } else {
        Some(stem)
    }
}

/// Where the children of the module in `file` live: next to a `mod.rs` (or a file loaded
/// through `#[path]`), in a directory named after the module otherwise.
fn child_dir(file: &Path, path_attr: Option<()>) -> PathBuf {
    let parent = file.parent().unwrap_or(Path::new("")).to_path_buf();
    if path_attr.is_some() || file.file_name().is_some_and(|n| n == "mod.rs") {
        parent
    } else {
        parent.join(file.file_stem().unwrap_or_default())
    }
}

struct State {
    /// The root module's name (for the `crate::<name>` check).
    module: String,
    files: Vec<PathBuf>,
    labels: BTreeMap<String, Vec<(PathBuf, Position)>>,
    errors: Vec<Error>,
    /// The files of the tree after the first pass, each after its children (the root last).
    nodes: Vec<Node>,
}

/// A file of the module tree transpiled without the crate index, and what splicing its final
/// text needs.
struct Node {
    /// The file (for errors).
    file: PathBuf,
    pass: FirstPass,
    /// The first pass's layout (reused when the second pass leaves the text as it is).
    layout: Layout,
    /// The root file (whose inner attributes are removed from the copy).
    root: bool,
    /// The nodes of its `mod name;` items, in order.
    children: Vec<usize>,
}

/// Where an instrumented file's `mod name;` items end (their `;`, in order), and which lines
/// hold its inner attributes when it is the root file (an `include!` cannot carry them).
struct Layout {
    semis: Vec<Position>,
    remove_lines: Vec<(usize, usize)>,
}

impl Layout {
    /// The layout of a parsed instrumented file.
    fn of(parsed: &syn::File, root: bool) -> Layout {
        let mut semis = Vec::new();
        mod_semis(&parsed.items, &mut semis);
        let remove_lines = if root {
            let lines = |a: &syn::Attribute| (a.span().start().line, a.span().end().line);
            parsed.attrs.iter().map(lines).collect()
        } else {
            Vec::new()
        };
        Layout {
            semis,
            remove_lines,
        }
    }
}

/// The `;` of every `mod name;` in `items` and in their inline modules, in the order
/// [`collect_children`] finds them.
fn mod_semis(items: &[syn::Item], out: &mut Vec<Position>) {
    for item in items {
        let syn::Item::Mod(m) = item else { continue };
        match (&m.content, &m.semi) {
            (Some((_, inner)), _) => mod_semis(inner, out),
            (None, Some(semi)) => out.push(Position::of(semi.span)),
            (None, None) => {}
        }
    }
}

/// A `mod name;` of an instrumented file: which file holds it.
struct Child {
    /// Where the `mod` item is in the source (for errors).
    declared: Position,
    file: PathBuf,
    dir: PathBuf,
    module: String,
}

impl State {
    /// Phase one: transpiles the module in `file` and, depth first, its children, each without
    /// the crate index (`file::first_pass`), and records them in `self.nodes`. Returns the
    /// module's node; `None` after an error (recorded in `self.errors`).
    fn read(&mut self, file: &Path, module: &str, dir: &Path, root: bool) -> Option<usize> {
        self.files.push(file.to_path_buf());
        let source = match std::fs::read_to_string(file) {
            Ok(s) => s,
            Err(e) => {
                self.errors.push(Error::io(file, e));
                return None;
            }
        };
        self.check_crate_paths(file, &source);
        let origin = file.display().to_string();
        let pass = match crate::file::first_pass(&source, file, &origin, module, false) {
            Ok(p) => p,
            Err(e) => {
                self.errors.push(e);
                return None;
            }
        };
        for (name, pos) in &pass.out.labels {
            self.labels
                .entry(name.clone())
                .or_default()
                .push((file.to_path_buf(), *pos));
        }
        let parsed = match syn::parse_file(&pass.out.text) {
            Ok(f) => f,
            Err(e) => {
                self.errors.push(Error::from_syn(file, &e));
                return None;
            }
        };
        let src = syn::parse_file(&source).ok();
        if root {
            self.check_inner_attributes(file, src.as_ref());
        }
        let children = children_of(&parsed, src.as_ref(), file, dir, module);
        let mut nodes = Vec::new();
        let mut failed = false;
        for c in children {
            if !c.file.is_file() {
                self.errors.push(Error::source(
                    file,
                    c.declared,
                    format!(
                        "file not found for module `{}`: {}",
                        c.module,
                        c.file.display()
                    ),
                ));
                failed = true;
                continue;
            }
            match self.read(&c.file, &c.module, &c.dir, false) {
                Some(k) => nodes.push(k),
                None => failed = true,
            }
        }
        if failed {
            return None;
        }
        self.nodes.push(Node {
            file: file.to_path_buf(),
            layout: Layout::of(&parsed, root),
            pass,
            root,
            children: nodes,
        });
        Some(self.nodes.len() - 1)
    }

    /// The crate index of every file read (what a loop body of the tree may reach).
    fn index(&self) -> CrateIndex {
        CrateIndex::new(
            self.nodes
                .iter()
                .map(|n| (&*n.pass.out.facts, n.pass.out.sites.as_slice())),
        )
    }

    /// Phase two: every file finished with the crate index (`FirstPass::finish`), children
    /// spliced into their parents; the root's text, or `None` after an error (recorded).
    fn finish(&mut self, index: &CrateIndex) -> Option<String> {
        let nodes = std::mem::take(&mut self.nodes);
        let mut texts: Vec<Option<String>> = Vec::with_capacity(nodes.len());
        for node in nodes {
            let text = self.splice(node, index, &mut texts);
            texts.push(text);
        }
        texts.pop().flatten()
    }

    /// The final text of `node` with its children's final texts (in `texts`, finished before
    /// it) inlined into its `mod name;` items.
    fn splice(
        &mut self,
        node: Node,
        index: &CrateIndex,
        texts: &mut [Option<String>],
    ) -> Option<String> {
        let first = node.pass.out.text.clone();
        let out = match node.pass.finish(index) {
            Ok(o) => o,
            Err(e) => {
                self.errors.push(e);
                return None;
            }
        };
        let layout = if out.text == first {
            node.layout
        } else {
            match syn::parse_file(&out.text) {
                Ok(parsed) => Layout::of(&parsed, node.root),
                Err(e) => {
                    self.errors.push(Error::from_syn(&node.file, &e));
                    return None;
                }
            }
        };
        if layout.semis.len() != node.children.len() {
            self.errors.push(Error::source(
                &node.file,
                Position { line: 1, column: 1 },
                "the instrumented copy lost or gained a `mod` item: please report this",
            ));
            return None;
        }
        let mut splices: Vec<(usize, String)> = Vec::new();
        for (semi, &k) in layout.semis.iter().zip(&node.children) {
            let text = texts[k].take()?;
            let Some(at) = offset(&out.text, *semi) else {
                self.errors.push(Error::source(
                    &node.file,
                    *semi,
                    "no `;` of a `mod` item at this place of the instrumented copy: please report this",
                ));
                return None;
            };
            splices.push((at, format!(" {{\n{text}}}")));
        }
        Some(assemble(out.text, splices, &layout.remove_lines))
    }

    /// The root file's inner attributes other than doc comments: an error each.
    fn check_inner_attributes(&mut self, file: &Path, source: Option<&syn::File>) {
        let Some(src) = source else { return };
        for a in src.attrs.iter().filter(|a| !a.path().is_ident("doc")) {
            self.errors.push(Error::source(
                file,
                Position::of(a.span()),
                "an inner attribute of the module's root file cannot be carried into the included copy: put it on the `mod` item that includes the copy",
            ));
        }
    }

    /// `crate::<root module>` in the source: from inside the copy it names the plain module.
    fn check_crate_paths(&mut self, file: &Path, source: &str) {
        let Ok(tokens) = source.parse::<TokenStream>() else {
            return; // the transpiler reports the lexing problem
        };
        let mut found = Vec::new();
        scan_crate_paths(tokens, &self.module, &mut found);
        for pos in found {
            self.errors.push(Error::source(
                file,
                pos,
                format!(
                    "`crate::{m}` names the plain module `{m}` from inside its instrumented copy: refer to the module's own items with `self::` or `super::` paths",
                    m = self.module
                ),
            ));
        }
    }
}

fn scan_crate_paths(tokens: TokenStream, module: &str, found: &mut Vec<Position>) {
    let tokens: Vec<TokenTree> = tokens.into_iter().collect();
    for (i, t) in tokens.iter().enumerate() {
        match t {
            TokenTree::Group(g) => scan_crate_paths(g.stream(), module, found),
            TokenTree::Ident(id) if id == "crate" => {
                let is_colon = |k: usize| matches!(tokens.get(k), Some(TokenTree::Punct(p)) if p.as_char() == ':');
                let after_dollar =
                    i > 0 && matches!(&tokens[i - 1], TokenTree::Punct(p) if p.as_char() == '$');
                if !after_dollar
                    && is_colon(i + 1)
                    && is_colon(i + 2)
                    && matches!(tokens.get(i + 3), Some(TokenTree::Ident(m)) if m == module)
                {
                    found.push(Position::of(id.span()));
                }
            }
            _ => {}
        }
    }
}

/// The `mod name;` items of the instrumented file `parsed`, with the files they load and
/// where the source (when it parses) declares them. `mod` items are copied as they are, in
/// order: the source's and the copy's lists match one to one.
fn children_of(
    parsed: &syn::File,
    source: Option<&syn::File>,
    file: &Path,
    dir: &Path,
    module: &str,
) -> Vec<Child> {
    let mut children = Vec::new();
    collect_children(&parsed.items, file, dir, module, true, &mut children);
    if let Some(src) = source {
        let mut in_source = Vec::new();
        collect_children(&src.items, file, dir, module, true, &mut in_source);
        if in_source.len() == children.len() {
            for (c, s) in children.iter_mut().zip(in_source) {
                c.declared = s.declared;
            }
        }
    }
    children
}

/// `text` with each splice (the byte offset of a `;`, and what replaces it) applied, and the
/// lines in `remove_lines` (1-based, inclusive ranges) dropped.
fn assemble(
    mut text: String,
    mut splices: Vec<(usize, String)>,
    remove_lines: &[(usize, usize)],
) -> String {
    splices.sort_by_key(|s| std::cmp::Reverse(s.0));
    for (at, with) in splices {
        text.replace_range(at..at + 1, &with);
    }
    if remove_lines.is_empty() {
        return text;
    }
    text.split_inclusive('\n')
        .enumerate()
        .filter(|(i, _)| {
            !remove_lines
                .iter()
                .any(|(a, b)| (*a..=*b).contains(&(i + 1)))
        })
        .map(|(_, l)| l)
        .collect()
}

/// The `mod name;` items of `items` (and of their inline modules), with the files they load.
fn collect_children(
    items: &[syn::Item],
    file: &Path,
    dir: &Path,
    module: &str,
    top: bool,
    out: &mut Vec<Child>,
) {
    for item in items {
        let syn::Item::Mod(m) = item else { continue };
        let name = m.ident.to_string();
        let path_attr = m.attrs.iter().find_map(|a| match &a.meta {
            syn::Meta::NameValue(nv) if nv.path.is_ident("path") => match &nv.value {
                syn::Expr::Lit(syn::ExprLit {
                    lit: syn::Lit::Str(s),
                    ..
                }) => Some(s.value()),
                _ => None,
            },
            _ => None,
        });
        let sub = if module.is_empty() {
            name.clone()
        } else {
            format!("{module}::{name}")
        };
        match (&m.content, &m.semi) {
            (Some((_, inner)), _) => {
                let d = match &path_attr {
                    Some(p) => dir.join(p),
                    None => dir.join(&name),
                };
                collect_children(inner, file, &d, &sub, false, out);
            }
            (None, Some(_)) => {
                let (child, attr) = match &path_attr {
                    // A `#[path]` outside inline modules is relative to the directory of the
                    // file that holds it; inside them, to the inline modules' directory.
                    Some(p) if top => (file.parent().unwrap_or(Path::new("")).join(p), Some(())),
                    Some(p) => (dir.join(p), Some(())),
                    None => {
                        let flat = dir.join(format!("{name}.rs"));
                        if flat.is_file() {
                            (flat, None)
                        } else {
                            (dir.join(&name).join("mod.rs"), None)
                        }
                    }
                };
                out.push(Child {
                    declared: Position::of(m.mod_token.span),
                    dir: child_dir(&child, attr),
                    file: child,
                    module: sub,
                });
            }
            (None, None) => {}
        }
    }
}

/// The byte offset of a 1-based line and column (in characters) in `text`.
fn offset(text: &str, pos: Position) -> Option<usize> {
    let mut line_start = 0;
    for _ in 1..pos.line {
        line_start += text[line_start..].find('\n')? + 1;
    }
    let line = &text[line_start..];
    let col = line.char_indices().nth(pos.column - 1).map(|(i, _)| i)?;
    Some(line_start + col)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn module_names() {
        assert_eq!(module_name(Path::new("src/sim.rs")).as_deref(), Some("sim"));
        assert_eq!(
            module_name(Path::new("src/sim/mod.rs")).as_deref(),
            Some("sim")
        );
        assert_eq!(module_name(Path::new("src/sim.txt")), None);
    }

    #[test]
    fn offsets_count_characters() {
        let text = "ab\nçd;\n";
        assert_eq!(offset(text, Position { line: 2, column: 3 }), Some(6));
        assert_eq!(&text[6..7], ";");
    }

    #[test]
    fn crate_paths_to_the_module_are_found() {
        let mut found = Vec::new();
        let src =
            "use crate::sim::x; fn f() { $crate::sim::y(); crate::other::z(); g(crate::sim::w) }";
        scan_crate_paths(src.parse().unwrap(), "sim", &mut found);
        assert_eq!(found.len(), 2);
    }
}
