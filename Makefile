# The two commands README.md promises: `make demo` (the main job, headless) and `make test`.
# Each installs what is missing (Debian packages, the venv) and builds first.
.PHONY: demo test deps build bench clean

demo:
	@tools/demo.sh

test:
	@tools/run_tests.sh

deps:
	@tools/setup_deps.sh

build: deps
	@tools/build.sh

clean:
	rm -rf ws
