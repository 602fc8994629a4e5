//! A grammar-based generator of syntactically valid Rust, driven by the fuzzer's bytes, so that
//! the transpiler target spends its time past the parser. It emits the constructs the
//! transpiler rewrites or must copy through (every Figure 6 rule, `if let` and let-chains,
//! `while let`, `match` with guards, `loop` with `break` values, labeled blocks, closures with
//! and without return types, `?` in closures and async blocks, `const fn`, const blocks, macros,
//! nested functions, impl blocks and trait default methods, odd return types), nested up to a
//! small depth. The programs do not type-check; only their syntax matters here.

use arbitrary::Unstructured;
use std::fmt::Write;

/// The source text generated from `data` (never fails: exhausted bytes give the smallest
/// choices).
pub fn file(data: &[u8]) -> String {
    let mut g = Gen {
        u: Unstructured::new(data),
        out: String::new(),
        depth: 0,
        in_loop: 0,
        labels: 0,
    };
    let n = g.range(1, 6);
    for _ in 0..n {
        g.item();
    }
    g.out
}

struct Gen<'a> {
    u: Unstructured<'a>,
    out: String,
    depth: usize,
    /// Number of enclosing loops (for `break` and `continue`).
    in_loop: usize,
    /// Counter for fresh labels.
    labels: usize,
}

const MAX_DEPTH: usize = 5;

const NAMES: &[&str] = &[
    "x", "y", "v", "i", "s", "state", "self", "t", "n", "_u", "r#type",
];
const FIELDS: &[&str] = &["pos", "len", "0", "x", "limit"];
const TYPES: &[&str] = &[
    "f64",
    "i32",
    "u8",
    "bool",
    "()",
    "Self",
    "Option<f64>",
    "Result<f64, String>",
    "Result<(), Box<dyn std::error::Error>>",
    "impl Iterator<Item = u8>",
    "impl Fn(f64) -> f64 + '_",
    "Box<dyn Fn() -> f64>",
    "&str",
    "&'a [T]",
    "Vec<Option<impl Sized>>",
    "[u8; N]",
    "[f64; { N + 1 }]",
    "(f64, i32)",
    "T",
    "<T as Tr>::Out",
    "!",
    "_",
    "Foo<'_>",
    "dyn Tr",
    "&mut Self",
    "fn(f64) -> f64",
    "m!()",
];
const MACROS: &[&str] = &[
    "println!(\"{}\", x)",
    "assert!(x < y)",
    "vec![1, 2, 3]",
    "matches!(x, Some(_))",
    "format!(\"{x}\")",
    "todo!()",
    "unreachable!()",
    "panic!(\"boom\")",
    "m!(if x { y })",
    "debug_assert_eq!(a, b)",
];

impl Gen<'_> {
    fn range(&mut self, lo: usize, hi: usize) -> usize {
        self.u.int_in_range(lo..=hi).unwrap_or(lo)
    }

    fn pick<'s>(&mut self, options: &[&'s str]) -> &'s str {
        options[self.range(0, options.len() - 1)]
    }

    fn flag(&mut self) -> bool {
        self.u.arbitrary::<bool>().unwrap_or(false)
    }

    fn w(&mut self, s: &str) {
        self.out.push_str(s);
    }

    fn nested(&mut self, f: impl FnOnce(&mut Self)) {
        self.depth += 1;
        f(self);
        self.depth -= 1;
    }

    fn deep(&self) -> bool {
        self.depth >= MAX_DEPTH
    }

    fn item(&mut self) {
        match self.range(0, 9) {
            0..=3 => self.function(false),
            4 => {
                self.w("impl<T> Foo<T> where T: Copy {\n");
                for _ in 0..self.range(1, 3) {
                    self.function(true);
                }
                self.w("}\n");
            }
            5 => {
                self.w("trait Tr {\n    type Out;\n");
                for _ in 0..self.range(1, 2) {
                    if self.flag() {
                        self.function(true);
                    } else {
                        self.w("fn required(&self) -> Self::Out;\n");
                    }
                }
                self.w("}\n");
            }
            6 => {
                self.w("mod m {\n    use super::*;\n");
                self.function(false);
                self.w("}\n");
            }
            7 => {
                let kw = self.pick(&["const", "static"]);
                write!(self.out, "{kw} C: f64 = ").ok();
                self.expr();
                self.w(";\n");
            }
            8 => self.w("macro_rules! m { ($($t:tt)*) => { if true { $($t)* } }; }\n"),
            _ => self.w("#[derive(Clone)] struct Foo<T> { pos: T, len: usize }\n"),
        }
    }

    fn function(&mut self, method: bool) {
        let qualifiers = self.pick(&["", "pub ", "const ", "async ", "unsafe ", "pub(crate) "]);
        let name = self.pick(&["f", "g", "step", "simulate", "r#match"]);
        let generics = self.pick(&[
            "",
            "<T>",
            "<'a, T: Tr>",
            "<const N: usize>",
            "<F: Fn(f64) -> f64>",
        ]);
        let params = if method {
            self.pick(&[
                "&self",
                "&mut self, x: f64",
                "self: Box<Self>",
                "mut self, v: &[f64]",
            ])
        } else {
            self.pick(&[
                "",
                "x: f64, y: f64",
                "v: &[f64], i: usize",
                "(a, b): (f64, f64)",
                "mut s: S",
            ])
        };
        write!(self.out, "{qualifiers}fn {name}{generics}({params})").ok();
        if self.flag() {
            let ty = self.pick(TYPES);
            write!(self.out, " -> {ty}").ok();
        }
        self.w(" ");
        self.block(true);
        self.w("\n");
    }

    /// A block; `tail` allows a tail expression.
    fn block(&mut self, tail: bool) {
        self.w("{\n");
        self.nested(|g| {
            let n = if g.deep() { 0 } else { g.range(0, 4) };
            for _ in 0..n {
                g.stmt();
            }
            if tail && g.flag() {
                g.expr();
                g.w("\n");
            }
        });
        self.w("}");
    }

    fn stmt(&mut self) {
        match self.range(0, 15) {
            0 => {
                let pat = self.pick(&["x", "mut y", "(a, b)", "Some(z)", "_"]);
                write!(self.out, "let {pat} = ").ok();
                self.expr();
                if pat == "Some(z)" {
                    self.w(" else { return }");
                }
                self.w(";\n");
            }
            1 => {
                self.w("if ");
                self.condition();
                self.w(" ");
                self.block(false);
                self.else_chain();
                self.w("\n");
            }
            2 => {
                self.w("while ");
                if self.flag() {
                    self.w("let Some(x) = v.pop()");
                } else {
                    self.condition();
                }
                self.w(" ");
                self.loop_body();
                self.w("\n");
            }
            3 => {
                let label = self.fresh_label();
                let pat = self.pick(&["i", "(i, x)", "_", "&x", "Point { x, y }"]);
                write!(self.out, "{label}for {pat} in ").ok();
                self.expr();
                self.w(" ");
                self.loop_body();
                self.w("\n");
            }
            4 => {
                self.w("let r = loop ");
                self.loop_body();
                self.w(";\n");
            }
            5 => {
                self.w("return");
                if self.flag() {
                    self.w(" ");
                    self.expr();
                }
                self.w(";\n");
            }
            6 => {
                self.w("let c = ");
                self.closure();
                self.w(";\n");
            }
            7 => {
                self.expr();
                self.w("?;\n");
            }
            8 => {
                let m = self.pick(MACROS);
                write!(self.out, "{m};\n").ok();
            }
            9 => {
                self.w("fn inner(x: f64) -> f64 ");
                self.block(true);
                self.w("\n");
            }
            10 if self.in_loop > 0 => {
                let kw = self.pick(&["break;", "continue;", "break 'outer;"]);
                self.w(kw);
                self.w("\n");
            }
            11 => {
                self.w("match ");
                self.expr();
                self.w(" {\n    Some(k) if ");
                self.condition();
                self.w(" => ");
                self.block(true);
                self.w(",\n    _ => {}\n}\n");
            }
            12 => {
                self.w("'blk: {\n    if ");
                self.condition();
                self.w(" { break 'blk; }\n}\n");
            }
            13 => {
                self.w("#[cfg(feature = \"x\")]\n");
                self.stmt();
            }
            _ => {
                self.expr();
                self.w(";\n");
            }
        }
    }

    fn fresh_label(&mut self) -> String {
        if self.flag() {
            self.labels += 1;
            format!("'outer: ")
        } else {
            String::new()
        }
    }

    fn loop_body(&mut self) {
        self.in_loop += 1;
        self.block(false);
        self.in_loop -= 1;
    }

    fn else_chain(&mut self) {
        match self.range(0, 3) {
            0 => {}
            1 => {
                self.w(" else ");
                self.block(true);
            }
            2 if !self.deep() => {
                self.w(" else if ");
                self.condition();
                self.w(" ");
                self.block(true);
                self.nested(|g| g.else_chain());
            }
            _ => {
                self.w(" else if let Some(q) = o ");
                self.block(true);
            }
        }
    }

    /// A boolean condition, with the operators IFTHEN and the RBST rules handle.
    fn condition(&mut self) {
        if self.deep() {
            self.comparison();
            return;
        }
        self.nested(|g| match g.range(0, 8) {
            0 | 1 => g.comparison(),
            2 => {
                g.condition();
                g.w(" && ");
                g.condition();
            }
            3 => {
                g.condition();
                g.w(" || ");
                g.condition();
            }
            4 => {
                g.w("!(");
                g.condition();
                g.w(")");
            }
            5 => {
                g.w("let Some(w) = ");
                g.expr();
                g.w(" && w > 0.0");
            }
            6 => {
                let m = g.pick(&["matches!(x, Some(_))", "v.is_empty()", "flag", "true"]);
                g.w(m);
            }
            7 => {
                g.w("(");
                g.condition();
                g.w(")");
            }
            _ => {
                g.w("{ ");
                g.expr();
                g.w(" }");
            }
        });
    }

    fn comparison(&mut self) {
        let op = self.pick(&["<", "<=", ">", ">=", "==", "!="]);
        self.atom();
        write!(self.out, " {op} ").ok();
        self.atom();
    }

    fn atom(&mut self) {
        match self.range(0, 6) {
            0 => {
                let n = self.pick(NAMES);
                self.w(n);
            }
            1 => {
                let n = self.pick(NAMES);
                let f = self.pick(FIELDS);
                write!(self.out, "{n}.{f}").ok();
            }
            2 => {
                let lit = self.pick(&[
                    "0.0", "1", "-2.5", "1e-6", "'c'", "\"s\"", "u8::MAX", "f64::NAN",
                ]);
                self.w(lit);
            }
            3 => self.w("v[i]"),
            4 => self.w("x.abs()"),
            5 => self.w("*r"),
            _ => self.w("(n as f64)"),
        }
    }

    fn closure(&mut self) {
        let head = self.pick(&[
            "|x: f64| -> f64 ",
            "move || ",
            "|s: &str| -> Result<f64, E> ",
            "async move ",
            "|a, b| ",
            "const || ",
            "|| -> impl Sized ",
        ]);
        self.w(head);
        self.block(true);
    }

    fn expr(&mut self) {
        if self.deep() {
            self.atom();
            return;
        }
        self.nested(|g| match g.range(0, 14) {
            0 | 1 => g.atom(),
            2 => {
                g.atom();
                let op = g.pick(&[" + ", " * ", " - ", " / ", " % ", " & "]);
                g.w(op);
                g.expr();
            }
            3 => {
                g.w("if ");
                g.condition();
                g.w(" ");
                g.block(true);
                g.w(" else ");
                g.block(true);
            }
            4 => g.block(true),
            5 => g.closure(),
            6 => {
                g.w("f(");
                g.expr();
                g.w(", ");
                g.expr();
                g.w(")");
            }
            7 => {
                g.expr();
                g.w(".map(|z| z + 1.0).unwrap_or(0.0)");
            }
            8 => {
                g.w("(");
                g.expr();
                g.w(")?");
            }
            9 => g.w("0..n"),
            10 => {
                g.w("const { ");
                g.expr();
                g.w(" }");
            }
            11 => {
                g.w("unsafe ");
                g.block(true);
            }
            12 => {
                g.w("match x { 0 => ");
                g.expr();
                g.w(", _ => ");
                g.expr();
                g.w(" }");
            }
            13 => {
                g.expr();
                g.w(".await");
            }
            _ => {
                g.w("[");
                g.expr();
                g.w("; 3]");
            }
        });
    }
}
