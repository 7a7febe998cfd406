# The two set-up commands of the README. Both install what is missing, build and run.
# Builds go to a target folder outside the clone so CI and repeated clones reuse it.
CARGO_TARGET_DIR ?= $(HOME)/.cache/locomap-target
export CARGO_TARGET_DIR

.PHONY: demo test setup

## make demo: generate the demo world if missing and run the demo end to end.
## It builds every target (tests and benches too) so the dependencies are compiled once, with
## the feature set `make test` needs, and `make test` afterwards only runs.
demo: setup
	cargo build --locked --workspace --all-targets
	"$(CARGO_TARGET_DIR)/debug/locomap" demo

## make test: the whole test suite (unit, CLI, golden and determinism tests) of all packages,
## then the examples in the library's documentation (`--all-targets` leaves doc tests out).
test:
	./scripts/setup.sh --test
	cargo test --locked --workspace --all-targets
	cargo test --locked --workspace --doc

setup:
	./scripts/setup.sh
