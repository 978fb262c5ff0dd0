# Developer commands; `just ci` runs exactly what `.ci/run` runs.

default:
    @just --list

# Format check, clippy (warnings denied), docs (warnings denied), tests: as CI.
ci:
    bash .ci/run

# Tests only (the README's test command).
test:
    cargo test --workspace --locked

# Criterion benchmarks of every hot path (release profile).
bench *ARGS:
    cargo bench --workspace {{ARGS}}

# Format the code.
fmt:
    cargo fmt --all

# API docs, with the KaTeX header for equations.
doc:
    cargo doc --workspace --no-deps --open
