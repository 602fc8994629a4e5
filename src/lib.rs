//! The Pylic case studies: for each simulator in `sims/`, the domain knowledge the paper's
//! planner needs (its meaningful events as trace predicates, GROW and CHOOSE), used by the
//! planner binaries in `src/bin/`; and the baselines shared by the case studies: the CEM-MPC ([`cem_mpc`]) and
//! Soft Actor-Critic ([`sac`]).

pub mod cem_mpc;
pub mod cli;
pub mod figure;
pub mod marble_maze;
pub mod marble_run;
pub mod output;
pub mod output_paths;
pub mod password_locomotion;
pub mod progress;
pub mod sac;
pub mod sim_steps;
pub mod sweep;
pub mod timing;
