//! Macros that instrumented code calls. They expand to method calls whose traits must be in
//! scope, which is why they are macros: generated code stays short and readable.

/// Opens a record site capturing the listed expressions as prog_state variables, named by their
/// source text: `site![v, state.pos]`. With no tape active it evaluates nothing.
/// `site![on; v]` first tests the boolean `on` (the function's `__pylic_tracing`), which saves
/// the thread-local read when it is false.
///
/// `site![if id; v, ..]` (and `site![on; if id; v, ..]`) opens the site of the `if` labelled
/// `id`: a tape whose record filter rejects that record before it is made captures nothing and
/// gives an inactive site (see [`record_if!`]).
#[macro_export]
macro_rules! site {
    (if $id:literal; $($e:expr),* $(,)?) => {
        if $crate::tracing() {
            $crate::instrument::cold_path();
            $crate::__use_capture!();
            $crate::instrument::Site::capture_if($id, &$crate::__vars![$($e),*])
        } else {
            $crate::instrument::Site::INACTIVE
        }
    };
    ($on:expr; if $id:literal; $($e:expr),* $(,)?) => {
        if $on {
            $crate::site![if $id; $($e),*]
        } else {
            $crate::instrument::Site::INACTIVE
        }
    };
    ($on:expr; $($e:expr),* $(,)?) => {
        if $on {
            $crate::site![$($e),*]
        } else {
            $crate::instrument::Site::INACTIVE
        }
    };
    ($($e:expr),* $(,)?) => {
        if $crate::tracing() {
            $crate::instrument::cold_path();
            $crate::__use_capture!();
            $crate::instrument::Site::capture(&$crate::__vars![$($e),*])
        } else {
            $crate::instrument::Site::INACTIVE
        }
    };
}

/// IFTHEN: records the `if` labelled `id`, capturing the variables `[v, ..]`, with the
/// robustness of `robust` (the condition's `Cond`, built by `lt!`, `gt!`, ..), and yields the
/// outcome the branch must take. When the tape's record filter rejects the record before it is
/// made (or no tape is active), nothing is captured and `plain`, the original condition, is
/// evaluated instead: `record_if!("col", [x], x < 0.0, ::pylic::lt!(x, 0.0))`.
#[macro_export]
macro_rules! record_if {
    ($id:literal, [$($e:expr),* $(,)?], $plain:expr, $robust:expr) => {{
        let __pylic_site = $crate::site![if $id; $($e),*];
        if __pylic_site.is_active() {
            __pylic_site.record_if($id, $robust)
        } else {
            $plain
        }
    }};
}

/// FORLOOP: starts an iteration of the loop labelled `id`, capturing its loop variables, when
/// `on` (the function's `__pylic_tracing`) is true; the [`Iteration`](crate::instrument::Iteration)
/// guard records the iteration's end when dropped: `let _it = iteration!(on; "id"; i);`.
///
/// `iteration!(on; "id"; i; skip ids ["a", ..] names ["v", ..])` begins it with the summary of
/// what the loop's body may record ([`Body`](crate::instrument::Body)), so that the guard's
/// `skips()` tells whether the record filter keeps nothing made inside this iteration; the tape
/// judges every iteration. `iteration!(on; "id"; i; loop __pylic_loop)` begins it from the
/// [`Loop`](crate::instrument::Loop) that [`for_loop!`](crate::for_loop) made before the loop
/// (what the transpiler emits): the same verdicts, most of them reached without the tape.
#[macro_export]
macro_rules! iteration {
    // Not marked cold: the body of an iteration skipped here runs the source's code, which
    // the compiler must optimise (inline) as it does the source's; a skip that can only come
    // from a cold branch would make that body cold too.
    ($on:expr; $id:literal; $($e:expr),*; loop $loop:ident) => {
        if $on {
            $crate::__use_capture!();
            $loop.begin(&$crate::__vars![$($e),*])
        } else {
            $crate::instrument::Iteration::inactive($id)
        }
    };
    ($on:expr; $id:literal; $($e:expr),*; skip ids [$($ids:literal),* $(,)?] names [$($names:literal),* $(,)?]) => {
        if $on {
            $crate::instrument::cold_path();
            $crate::__use_capture!();
            $crate::instrument::Iteration::begin_skipping(
                $id,
                &$crate::__vars![$($e),*],
                &$crate::instrument::Body { ids: &[$($ids),*], names: &[$($names),*] },
            )
        } else {
            $crate::instrument::Iteration::inactive($id)
        }
    };
    ($on:expr; $id:literal; $($e:expr),* $(,)?) => {
        if $on {
            $crate::instrument::cold_path();
            $crate::__use_capture!();
            $crate::instrument::Iteration::begin_with($id, &$crate::__vars![$($e),*])
        } else {
            $crate::instrument::Iteration::inactive($id)
        }
    };
}

/// FORLOOP, once per run of a loop whose body the transpiler summarised: the
/// [`Loop`](crate::instrument::Loop) that begins its iterations (`iteration!(..; loop ..)`),
/// from the loop's ID, the variables its iterations capture (only their names are used) and the
/// summary of its body: `let l = for_loop!(on; "id"; i; skip ids ["a", ..] names ["v", ..]);`.
/// The transpiler puts the loop and this statement in a block of their own.
#[macro_export]
macro_rules! for_loop {
    ($on:expr; $id:literal; $($e:expr),*; skip ids [$($ids:literal),* $(,)?] names [$($names:literal),* $(,)?]) => {
        if $on {
            $crate::instrument::Loop::plan(
                $id,
                &[$(stringify!($e)),*],
                &$crate::instrument::Body { ids: &[$($ids),*], names: &[$($names),*] },
            )
        } else {
            $crate::instrument::Loop::inactive($id)
        }
    };
}

#[doc(hidden)]
#[macro_export]
macro_rules! __comparison {
    ($method:ident, $op:tt, $a:expr, $b:expr) => {
        match (&$a, &$b) {
            (__pylic_l, __pylic_r) => {
                #[allow(unused_imports)]
                use $crate::instrument::robustness::{ViaAny as _, ViaInt as _, ViaReal as _, ViaRealRef as _};
                let __pylic_taken = *__pylic_l $op *__pylic_r;
                (&&&&$crate::instrument::Cmp(__pylic_l, __pylic_r)).$method(__pylic_taken)
            }
        }
    };
}

/// RBSTLT: `a < b` as a [`Cond`](crate::instrument::Cond), robustness `b - a`.
#[macro_export]
macro_rules! lt {
    ($a:expr, $b:expr) => {
        $crate::__comparison!(lt, <, $a, $b)
    };
}

/// `a <= b` as a [`Cond`](crate::instrument::Cond), robustness `b - a` (positive margin at ties).
#[macro_export]
macro_rules! le {
    ($a:expr, $b:expr) => {
        $crate::__comparison!(le, <=, $a, $b)
    };
}

/// `a > b` as a [`Cond`](crate::instrument::Cond), robustness `a - b`.
#[macro_export]
macro_rules! gt {
    ($a:expr, $b:expr) => {
        $crate::__comparison!(gt, >, $a, $b)
    };
}

/// `a >= b` as a [`Cond`](crate::instrument::Cond), robustness `a - b` (positive margin at ties).
#[macro_export]
macro_rules! ge {
    ($a:expr, $b:expr) => {
        $crate::__comparison!(ge, >=, $a, $b)
    };
}

/// `a == b` as a [`Cond`](crate::instrument::Cond), robustness `-|a - b|` (positive margin when
/// equal).
#[macro_export]
macro_rules! eq {
    ($a:expr, $b:expr) => {
        $crate::__comparison!(eq, ==, $a, $b)
    };
}

/// `a != b` as a [`Cond`](crate::instrument::Cond), robustness `|a - b|` (negative margin when
/// equal).
#[macro_export]
macro_rules! ne {
    ($a:expr, $b:expr) => {
        $crate::__comparison!(ne, !=, $a, $b)
    };
}

/// RETURN: records a `ReturnNode` for `value` (already evaluated, usually a variable of the
/// function's declared return type) and yields it.
///
/// `ret!(id, value)` records no variables besides the value; `ret!(id, value, site)` records the
/// variables captured in `site` (taken before the returned expression was evaluated). A leading
/// `frame;` also marks the function's `?` frame as returned.
#[macro_export]
macro_rules! ret {
    ($frame:ident; $($rest:tt)*) => {{
        let __pylic_value = $crate::ret!($($rest)*);
        $frame.returned();
        __pylic_value
    }};
    ($id:expr, $value:expr) => {{
        let __pylic_value = $value;
        if $crate::tracing() {
            $crate::__use_capture!();
            $crate::instrument::Site::record_return_now($id, $crate::__captured!(__pylic_value));
        }
        __pylic_value
    }};
    ($id:expr, $value:expr, $site:expr) => {{
        let __pylic_site: $crate::instrument::Site = $site;
        let __pylic_value = $value;
        if __pylic_site.is_active() {
            $crate::__use_capture!();
            __pylic_site.record_return($id, $crate::__captured!(__pylic_value));
        }
        __pylic_value
    }};
}

/// RETURN: records a `ReturnNode` for `value` (a place, read by reference) when `on` is true.
///
/// `returned!(on, id, value)`; `returned!(on, id, value, frame f)` also marks the function's `?`
/// frame `f` as returned; `returned!(site s, id, value)` records the variables captured in the
/// site `s` (taken before the returned expression was evaluated).
#[macro_export]
macro_rules! returned {
    (site $site:expr, $id:expr, $value:expr $(, frame $frame:ident)?) => {{
        let __pylic_site: $crate::instrument::Site = $site;
        if __pylic_site.is_active() {
            $crate::__use_capture!();
            __pylic_site.record_return($id, $crate::__captured!($value));
            $( $frame.returned(); )?
        }
    }};
    ($on:expr, $id:expr, $value:expr $(, frame $frame:ident)?) => {
        if $on {
            $crate::instrument::cold_path();
            $crate::__use_capture!();
            $crate::instrument::Site::record_return_now($id, $crate::__captured!($value));
            $( $frame.returned(); )?
        }
    };
}

/// Runs `body` out of line, in a closure written here (in this crate's edition, 2024), through
/// [`instrument::traced`](crate::instrument::traced). A closure's captures follow the edition of
/// the code that spells it: written in an edition-2015 or 2018 crate, `|| self.capacity`
/// captures all of `self`, which conflicts with a live borrow of another field (E0502); spelt
/// here it captures only the field, in every edition of the calling crate.
#[macro_export]
macro_rules! traced {
    ($($body:tt)*) => {
        $crate::instrument::traced(|| { $($body)* })
    };
}

/// Brings the capture traits into scope for [`__captured!`] (autoref specialisation picks the
/// most specific one for each captured value's type).
#[doc(hidden)]
#[macro_export]
macro_rules! __use_capture {
    () => {
        #[allow(unused_imports)]
        use $crate::instrument::capture::{
            CaptureAny as _, CapturePlain as _, CaptureReal as _, CaptureRealRef as _,
        };
    };
}

/// The capture of the place `e` (a number keeps its type, anything else a printable form);
/// needs [`__use_capture!`] in scope.
#[doc(hidden)]
#[macro_export]
macro_rules! __captured {
    ($e:expr) => {
        (&&&&$crate::instrument::Probe(&$e)).captured()
    };
}

/// The prog_state variables `[(name, capture), ..]` of a site, named by their source text;
/// needs [`__use_capture!`] in scope.
#[doc(hidden)]
#[macro_export]
macro_rules! __vars {
    ($($e:expr),*) => {
        [$( (stringify!($e), $crate::__captured!($e)) ),*]
    };
}
