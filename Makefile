# polarsmc: every target sets itself up from environment.lock.
# The venv is installed by uv (locked in environment.lock, bootstrapped by pip from the
# lock's own hashed entry): the same hash-checked wheels as pip installs, in about 25 s
# instead of pip's 170 s on this 2-core machine (measured; see the commit).
# uv, unlike pip, compiles the installed modules to bytecode only when asked
# (--compile-bytecode: 37 s for a fresh venv here, against 2 s).  Without it, where
# PYTHONDONTWRITEBYTECODE is set (as on the build machine), no process ever writes a
# .pyc, and every one (each notebook's kernel, each CLI a test starts) compiled numba,
# pandas, matplotlib... from source: `polarsmc run --scenario all` took 5.3 s instead of
# 2.4 s, chapter 13's imports in a kernel 4.9 s instead of 1.3 s.  The book's recipe
# compiles polarsmc itself, whose sources change after the venv is made.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed
EXTRAS := test,book,dev,sweep,control

.PHONY: venv book pdf test bench bench-fresh bench-compare identity lock lab clean

venv: $(STAMP)

$(STAMP): environment.lock pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	awk '/^uv==/ {p = 1; print; next} p && /^[^ ]/ {p = 0} p' environment.lock > $(VENV)/uv.txt
	$(BIN)/python -m pip install --quiet --require-hashes --no-deps --only-binary :all: \
	    -r $(VENV)/uv.txt
	$(BIN)/uv pip install --quiet --require-hashes --no-deps --only-binary :all: \
	    --compile-bytecode --python $(BIN)/python -r environment.lock
	$(BIN)/python -m pip install --quiet --no-deps --no-build-isolation -e .
	$(BIN)/python -m ipykernel install --sys-prefix --name python3 >/dev/null
	touch $(STAMP)

# `make book` is a file target, _build/book.keys: it runs again only when a file it reads
# is newer, and then executes only the notebooks whose key changed.  A notebook's key is a
# SHA-256 of its code cells, every tracked file under polarsmc/, environment.lock,
# pyproject.toml and the project files its code names (book/_ext/downloads.py);
# jupyter-cache alone matches on the code cells, so it would serve an older package's
# outputs.  `prepare` drops the cached run of each notebook whose key differs from the
# one the cache holds (all of them when the package changed; none when only prose did),
# then the outdated notebooks run two at a time (one per core) and the build reads the
# cache.  Before they run, polarsmc.sim.warm compiles the two simulation loops, one per
# core (on a cold cache the first two notebooks would otherwise both compile both, about
# 35 s each).  So `make test` after `make book` executes nothing again for the book.  (git's
# index is a prerequisite: after a commit, 18_environment, which prints the commit and
# the tree's state, is executed again, alone.)
NOTEBOOKS := $(wildcard $(addsuffix .ipynb,$(shell sed -n -e 's|^root: *||p' -e 's|^ *- file: *||p' _toc.yml)))
CACHE     := _build/.jupyter_cache
BOOK      := _build/book.keys
PACKAGE   := $(wildcard $(shell git ls-files polarsmc 2>/dev/null || find polarsmc -type f))
BOOK_SRC  := $(NOTEBOOKS) $(PACKAGE) environment.lock pyproject.toml _toc.yml _config.yml \
             $(filter-out benchmarks/book.json benchmarks/fresh.json,$(wildcard benchmarks/*.json)) \
             $(wildcard book/*.md book/*.bib book/_ext/*.py) \
             $(shell find book/_static book/_extra -type f 2>/dev/null) \
             $(wildcard $(shell git rev-parse --git-path index 2>/dev/null))

book: $(BOOK)

$(BOOK): $(STAMP) $(BOOK_SRC)
	rm -f $(BOOK)
	$(BIN)/python -m compileall -q polarsmc
	$(BIN)/python book/_ext/downloads.py prepare $(CACHE) $(NOTEBOOKS)
	$(BIN)/python -m polarsmc.studies.store prune
	$(BIN)/python -m polarsmc.sim.warm
	printf 'y\n' | $(BIN)/jcache notebook -p $(CACHE) add $(NOTEBOOKS) >/dev/null
	$(BIN)/jcache project -p $(CACHE) execute --executor local-parallel --timeout 600
	$(BIN)/python -m polarsmc.studies.store records _build/results/records.md
	rm -rf _build/html _build/.doctrees _build/jupyter_execute
	$(BIN)/jupyter-book build . --path-output . -W -n --keep-going
	cp $(CACHE)/polarsmc-keys.json $(BOOK)

# the whole book as one PDF, printed offline by Debian's chromium: _build/pdf/polarsmc.pdf
# (after `make book` it reuses that build's executed notebooks; see book/_ext/pdf.py)
pdf: venv
	$(BIN)/python book/_ext/pdf.py

# On both cores, a file at a time (an executed notebook is one file, so nbval keeps its
# cells in order in one kernel); XDIST= runs it serially.  The warning a notebook's import
# once printed under two workers came from the tests' own cached functions, compiled into
# polarsmc's cache and then checked by unpickling them; that cache now holds and reads
# only polarsmc's functions, each file checked by its SHA-256 (polarsmc/base/numba_cache.py).
# The reproducibility check stays nbval's strict comparison of every notebook (a second
# execution in a fresh kernel must print every number as the build did); it costs one
# more execution of the book, so it runs once per notebook key: conftest.py skips a
# notebook whose key _build/reproduced.json says it has already passed
# (POLARSMC_REPRODUCE=all make test compares all).  A second jupyter-cache run compared by
# hand would cost the same execution and lose nbval's per-cell report.
#
# The heavy studies (maps, long batches, the ledger) live in a results store,
# _build/results (polarsmc/studies/store.py): the build computes each once, and every
# chapter that asks the same question reads it.  So that nbval's second execution still
# computes the stored numbers again, make test runs it with POLARSMC_STORE_MODE=verify:
# each stored study is checked once in the new process, bit for bit: a region map by
# re-running a seeded 2 % of its runs (at least 64), a sensitivity map a tenth of its
# points, an initial-posture study 5 % of its runs, any other study whole (tests get a
# store of their own: conftest.py).  What this checks that the identity tests do not: the
# book's own pipeline (its arguments, seeds, ordering and tables) gives the same bytes
# in a new process; it costs the book's cheap cells once more and those samples.
XDIST ?= -n 2 --dist loadfile
test: $(BOOK)
	POLARSMC_STORE_MODE=verify $(BIN)/python -m pytest $(XDIST) --durations=25

# (benchmarks/headline.py alone takes about 10 minutes on the 2-core machine)
bench: venv
	$(BIN)/python benchmarks/run.py
	$(BIN)/python benchmarks/cli_floor.py
	$(BIN)/python benchmarks/continuous.py
	$(BIN)/python benchmarks/settle.py
	$(BIN)/python benchmarks/headline.py
	$(BIN)/python benchmarks/book.py --alone

# the newcomer's two commands timed from a fresh clone of HEAD (about ten minutes;
# --alone adds make test alone from a second clone): benchmarks/fresh.py
bench-fresh:
	$(PYTHON) benchmarks/fresh.py $(ARGS)

# the simulator's speed beside another commit's: make bench-compare REV=HEAD~1
bench-compare: venv
	$(BIN)/python benchmarks/side_by_side.py $(REV)

# results beside another commit's, configuration by configuration: make identity REV=...
identity: venv
	$(BIN)/python benchmarks/identity.py $(REV)

lock: venv
	$(BIN)/uv pip compile pyproject.toml --extra test --extra book --extra dev --extra sweep \
	    --extra control --generate-hashes --python-version 3.11 \
	    --python-platform x86_64-manylinux_2_28 --no-header -o environment.lock

lab: venv
	$(BIN)/jupyter lab book/

clean:
	rm -rf _build $(VENV) .pytest_cache
	find . -name __pycache__ -type d -prune -exec rm -rf {} +
