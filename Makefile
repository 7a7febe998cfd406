# The two set-up commands of the README. Both install what is missing, build and run.
# Builds go to a target folder outside the clone so CI and repeated clones reuse it.
CARGO_TARGET_DIR ?= $(HOME)/.cache/locomap-target
export CARGO_TARGET_DIR

.PHONY: demo test setup

## make demo: generate the demo world if missing and run the demo end to end.
demo: setup
	cargo run --locked --bin locomap -- demo

## make test: the whole test suite (unit, CLI, golden and determinism tests).
test: setup
	cargo test --locked --all-targets

setup:
	./scripts/setup.sh
