//! SOLVE: find theta with positive robustness (CMA-ES and gradient ascent, Algorithm 2).
