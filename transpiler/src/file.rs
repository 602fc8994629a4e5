//! Transpiling one source file: parse, read labels, apply the rules, pretty-print.

use crate::error::{Error, Position};
use crate::labels;
use crate::pass_through::PassThrough;
use crate::reach::{CrateIndex, FileFacts};
use crate::rules::{Mode, Rewriter, Site};
use proc_macro2::TokenStream;
use std::collections::BTreeMap;
use std::path::Path;
use syn::visit_mut::VisitMut;

/// The instrumented text of one file and what was instrumented in it.
#[derive(Clone, Debug)]
pub struct FileOutput {
    /// The pretty-printed, instrumented source.
    pub text: String,
    /// Every instrumented construct, in source order of rewriting.
    pub sites: Vec<Site>,
    /// The labels of the file, with where they were written.
    pub labels: Vec<(String, Position)>,
    /// What was copied through uninstrumented.
    pub passed_through: PassThrough,
    /// How many `for` loops may skip iterations a record filter keeps nothing of (only when
    /// the file was transpiled with its crate's index, see [`crate::reach`]).
    pub skippable_loops: usize,
    /// What the file contributes to its crate's index.
    pub(crate) facts: Box<FileFacts>,
}

/// Transpiles one file's source. `file` names it in errors and in the generated header;
/// `module` is its module path in the crate (`""` for the crate root), used in position-based
/// IDs.
///
/// A file alone does not show what its functions call in other files, so no loop of it skips
/// iterations; [`transpile_sources`] and the crate transpiler read the whole crate first.
pub fn transpile_source(source: &str, file: &Path, module: &str) -> Result<FileOutput, Error> {
    transpile_file(
        source,
        file,
        &file.display().to_string(),
        module,
        false,
        None,
    )
}

/// Transpiles the files of one crate, given as `(file, module path, source)`: each as
/// [`transpile_source`] does, and then, with what the whole crate's functions call and record
/// known ([`crate::reach`]), the files with loops again, so that their loops may skip the
/// iterations a record filter keeps nothing of. The crate transpiler does the same with the
/// files it reads.
pub fn transpile_sources(files: &[(&Path, &str, &str)]) -> Result<Vec<FileOutput>, Error> {
    let first = files
        .iter()
        .map(|(file, module, source)| transpile_source(source, file, module))
        .collect::<Result<Vec<_>, Error>>()?;
    let index = CrateIndex::new(first.iter().map(|o| (&*o.facts, o.sites.as_slice())));
    files
        .iter()
        .zip(first)
        .map(|((file, module, source), out)| {
            if has_loops(&out) {
                transpile_file(
                    source,
                    file,
                    &file.display().to_string(),
                    module,
                    false,
                    Some(&index),
                )
            } else {
                Ok(out)
            }
        })
        .collect()
}

/// True when the instrumented text holds a loop record: only then can a crate index change it.
pub(crate) fn has_loops(out: &FileOutput) -> bool {
    out.text.contains("::pylic::iteration!(")
}

/// [`transpile_source`], naming the source as `origin` in the generated header (errors name
/// `file`), and for a crate root of an edition-2015 crate when `extern_runtime` is set: there
/// `::pylic::..` names an item of the crate root, so the root gets `extern crate pylic;`.
pub(crate) fn transpile_file(
    source: &str,
    file: &Path,
    origin: &str,
    module: &str,
    extern_runtime: bool,
    index: Option<&CrateIndex>,
) -> Result<FileOutput, Error> {
    let mut ast =
        syn::parse_file(source).map_err(|e| match crate::delimiters::find_problem(source) {
            Some((position, message)) => Error::source(file, position, message),
            None => Error::from_syn(file, &e),
        })?;
    // Every label comment contains `ID:`; a file without that text has no labels (nor label
    // errors), so neither its token stream (for the string-literal check) nor the collect pass
    // (which only serves to attach labels) is needed. Most files are like that.
    let found = if labels::may_have_labels(source) {
        let tokens: TokenStream = tokens_of(source);
        labels::scan(file, source, &tokens).map_err(Error::Many)?
    } else {
        Vec::new()
    };
    let label_names = found.iter().map(|l| (l.name.clone(), l.position)).collect();

    let attached = if found.is_empty() {
        BTreeMap::new()
    } else {
        let mut collect = Rewriter::new(module, Mode::Collect(Vec::new()));
        collect.visit_file_mut(&mut ast.clone());
        let Mode::Collect(constructs) = collect.mode else {
            unreachable!()
        };
        labels::attach(file, found, &constructs).map_err(|mut v| {
            if v.len() == 1 {
                v.remove(0)
            } else {
                Error::Many(v)
            }
        })?
    };

    let facts = Box::new(FileFacts::of(&ast, module));
    let mut rewrite = Rewriter::new(module, Mode::Rewrite(&attached));
    rewrite.index = index;
    rewrite.visit_file_mut(&mut ast);
    if extern_runtime {
        ast.items.insert(
            0,
            syn::parse_quote!(
                #[allow(unused_extern_crates)]
                extern crate pylic;
            ),
        );
    }
    // A shebang (and a frontmatter) must open the file: the header comes after them.
    let prefix = if ast.shebang.is_some() || ast.frontmatter.is_some() {
        let head = syn::File {
            shebang: ast.shebang.take(),
            frontmatter: ast.frontmatter.take(),
            attrs: Vec::new(),
            items: Vec::new(),
        };
        crate::printing::unparse(head)
    } else {
        String::new()
    };
    let body = crate::printing::unparse(ast);
    let text = format!(
        "{prefix}// @generated by pylic-transpiler from {origin}. Do not edit: edit the source and rebuild.\n{body}"
    );
    Ok(FileOutput {
        text,
        sites: rewrite.sites,
        labels: label_names,
        passed_through: rewrite.passed,
        skippable_loops: rewrite.skippable_loops,
        facts,
    })
}

/// The token stream of a file, for locating string literals; empty when the text is not a
/// token stream on its own (a shebang line, for example), which only loses the literal check.
fn tokens_of(source: &str) -> TokenStream {
    let body = match source.strip_prefix("#!") {
        Some(rest) if !rest.trim_start().starts_with('[') => {
            // keep line numbers: blank out the shebang line
            let nl = source.find('\n').unwrap_or(source.len());
            format!("{}{}", " ".repeat(nl), &source[nl..])
        }
        _ => source.to_string(),
    };
    body.parse().unwrap_or_default()
}
