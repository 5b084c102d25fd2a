# Developer shortcuts. `make test` is the README's test command.
PY ?= python3

.PHONY: dev test test-rust test-py bench bench-rust bench-py report reproduce docs clean

dev:
	$(PY) -m pip install -e ".[test]"

test:
	$(PY) -m pip install -e ".[test]" && cargo test --release && $(PY) -m pytest

test-rust:
	cargo test --release

test-py:
	$(PY) -m pytest

bench: bench-rust bench-py

bench-rust:
	cargo bench

bench-py:
	$(PY) benches/bench_python.py

report:
	parakin analyze fast-2001 --out report/fast-2001
	parakin analyze h4-chapter --out report/h4-chapter

reproduce:
	parakin reproduce --out report/reproduce

# API documentation (Sphinx, warnings are errors); needs `pip install -e ".[docs]"`
docs:
	PY=$(PY) bash docs/build.sh

clean:
	cargo clean
	rm -rf report build dist python/parakin/*.so docs/_build
