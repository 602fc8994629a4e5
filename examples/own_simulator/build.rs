//! Instruments the simulator module `src/sim.rs` into `$OUT_DIR/sim.rs` before the crate is
//! compiled (and again whenever `src/sim.rs` changes); `src/lib.rs` includes it as `sim_traced`.

fn main() {
    pylic_transpiler::compile("src/sim.rs");
}
