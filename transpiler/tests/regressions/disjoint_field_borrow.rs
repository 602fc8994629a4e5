//! Found on smallvec 1.16.6 (`src/lib.rs:1458`, edition 2018): a condition that reads a field
//! while another field is mutably borrowed. Edition-2018 closures capture whole variables,
//! not disjoint fields, so a recording closure that read `self.capacity` captured all of
//! `self` and the instrumented copy failed with E0502.

/// A counter kept in the first slot of `data`.
pub struct Counter {
    data: Vec<usize>,
    capacity: usize,
}

impl Counter {
    /// A counter with the given capacity.
    pub fn new(capacity: usize) -> Self {
        Counter {
            data: vec![0],
            capacity,
        }
    }

    /// Counts one, wrapping at the capacity.
    pub fn push(&mut self) {
        let len_ptr = &mut self.data[0];
        if *len_ptr == self.capacity {
            *len_ptr = 0;
        }
        *len_ptr += 1;
    }

    /// The same through a nested field and a local that holds a reference.
    pub fn push_nested(outer: &mut (Counter, usize)) -> usize {
        let slot = &mut outer.0.data[0];
        while *slot < outer.0.capacity && *slot < outer.1 {
            *slot += 1;
        }
        *slot
    }
}
