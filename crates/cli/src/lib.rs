//! The command line's library: what the `quadcog` binary's commands are
//! made of (one module of [`cmd`] a command), shared with the other front
//! end, the Python package (`crates/python`): the loaders with their
//! limits ([`common`]), the pre-flight ([`preflight`]), sharded runs.

pub mod common;
pub mod preflight;
pub mod shard;
pub mod shards;
/// One file a command: its arguments (`Args`, whose doc comment is the
/// command's help) and its `run`.
pub mod cmd {
    pub mod agreement;
    pub mod campaign;
    pub mod check;
    pub mod claims;
    pub mod compare;
    pub mod data;
    pub mod effects;
    pub mod events;
    pub mod export;
    pub mod golden;
    pub mod import;
    pub mod inspect;
    pub mod linearise;
    pub mod merge;
    pub mod mutants;
    pub mod power;
    pub mod run;
    pub mod scenarios;
    pub mod sweep;
}
