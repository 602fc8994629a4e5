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
    let (ast, attached, labels, facts) = parse(source, file, module, false)?;
    let origin = file.display().to_string();
    let (text, rewrite) = emit(ast, &attached, module, false, &origin, None);
    Ok(output(text, rewrite, labels, facts))
}

/// Transpiles the files of one crate, given as `(file, module path, source)`: each as
/// [`transpile_source`] does, and then, with what the whole crate's functions call and record
/// known ([`crate::reach`]), the files with loops again, so that their loops may skip the
/// iterations a record filter keeps nothing of. The crate transpiler does the same with the
/// files it reads.
pub fn transpile_sources(files: &[(&Path, &str, &str)]) -> Result<Vec<FileOutput>, Error> {
    let first = files
        .iter()
        .map(|(file, module, source)| {
            first_pass(source, file, &file.display().to_string(), module, false)
        })
        .collect::<Result<Vec<_>, Error>>()?;
    let index = CrateIndex::new(
        first
            .iter()
            .map(|f| (&*f.out.facts, f.out.sites.as_slice())),
    );
    first.into_iter().map(|f| f.finish(&index)).collect()
}

/// A file transpiled without its crate's index, and what a second pass with the index needs:
/// only a file with loops can change (loops are the only construct the index changes), and only
/// when some loop body of the crate may skip at all ([`CrateIndex::may_skip`]: in big crates
/// some trait impl usually loops without end, and then nothing does). The parsed tree cannot be
/// kept for that pass: syn's trees are bound to the thread that parsed them (spans index a
/// per-thread source map), and the second pass may run on another thread.
pub(crate) struct FirstPass {
    /// The file's output without the index.
    pub(crate) out: FileOutput,
    again: Option<Box<Again>>,
}

/// What the second pass over a file needs: its source and how it is named and printed.
struct Again {
    source: String,
    file: std::path::PathBuf,
    origin: String,
    module: String,
    extern_runtime: bool,
}

impl From<FileOutput> for FirstPass {
    fn from(out: FileOutput) -> Self {
        FirstPass { out, again: None }
    }
}

impl FirstPass {
    /// The final output: transpiled again with the crate's index when that can change it.
    pub(crate) fn finish(self, index: &CrateIndex) -> Result<FileOutput, Error> {
        let Some(a) = self.again.filter(|_| index.may_skip()) else {
            return Ok(self.out);
        };
        let (ast, attached, _, _) = parse(&a.source, &a.file, &a.module, false)?;
        let (text, rewrite) = emit(
            ast,
            &attached,
            &a.module,
            a.extern_runtime,
            &a.origin,
            Some(index),
        );
        Ok(FileOutput {
            text,
            sites: rewrite.sites,
            passed_through: rewrite.passed,
            skippable_loops: rewrite.skippable_loops,
            ..self.out
        })
    }
}

/// The first pass of a file of a crate read whole (see [`FirstPass`]), naming the source as
/// `origin` in the generated header (errors name `file`), and for a crate root of an
/// edition-2015 crate when `extern_runtime` is set: there `::pylic::..` names an item of the
/// crate root, so the root gets `extern crate pylic;`. Errors as [`transpile_source`].
pub(crate) fn first_pass(
    source: &str,
    file: &Path,
    origin: &str,
    module: &str,
    extern_runtime: bool,
) -> Result<FirstPass, Error> {
    let (ast, attached, labels, facts) = parse(source, file, module, true)?;
    let (text, rewrite) = emit(ast, &attached, module, extern_runtime, origin, None);
    let again = (rewrite.loops > 0).then(|| {
        Box::new(Again {
            source: source.to_string(),
            file: file.to_path_buf(),
            origin: origin.to_string(),
            module: module.to_string(),
            extern_runtime,
        })
    });
    Ok(FirstPass {
        out: output(text, rewrite, labels, facts),
        again,
    })
}

type Parsed = (
    syn::File,
    BTreeMap<Position, labels::Attached>,
    Vec<(String, Position)>,
    Box<FileFacts>,
);

/// Parses a file, reads its labels and attaches them to constructs, and (with `facts`) collects
/// what the file contributes to its crate's index.
fn parse(source: &str, file: &Path, module: &str, facts: bool) -> Result<Parsed, Error> {
    let ast =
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
    let facts = Box::new(if facts {
        FileFacts::of(&ast, module)
    } else {
        FileFacts::default()
    });
    Ok((ast, attached, label_names, facts))
}

/// Applies the rules to a parsed file (with the crate's index, when there is one) and prints
/// it.
fn emit<'a>(
    mut ast: syn::File,
    attached: &'a BTreeMap<Position, labels::Attached>,
    module: &str,
    extern_runtime: bool,
    origin: &str,
    index: Option<&'a CrateIndex>,
) -> (String, Rewriter<'a>) {
    let mut rewrite = Rewriter::new(module, Mode::Rewrite(attached));
    rewrite.index = index;
    rewrite.visit_file_mut(&mut ast);
    (print(ast, extern_runtime, origin), rewrite)
}

fn output(
    text: String,
    rewrite: Rewriter<'_>,
    labels: Vec<(String, Position)>,
    facts: Box<FileFacts>,
) -> FileOutput {
    FileOutput {
        text,
        sites: rewrite.sites,
        labels,
        passed_through: rewrite.passed,
        skippable_loops: rewrite.skippable_loops,
        facts,
    }
}

/// Prints a rewritten file under the generated header.
fn print(mut ast: syn::File, extern_runtime: bool, origin: &str) -> String {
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
    format!(
        "{prefix}// @generated by pylic-transpiler from {origin}. Do not edit: edit the source and rebuild.\n{body}"
    )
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
