# foam-bulk: make targets mirror CI (.ci/run calls `make test`).
SHELL := /bin/bash
ROOT  := $(abspath .)
VENV  := $(ROOT)/.venv
PY    := $(VENV)/bin/python
TOOLCHAIN := $(ROOT)/build/toolchain/OpenFOAM
LIBDIR := $(ROOT)/build/lib
PLUGIN := $(LIBDIR)/libDruckerPragerCapViscosity.so
PLUGIN_SRC := $(filter-out %/lnInclude/%,$(wildcard src/DruckerPragerCapViscosity/*/*.[CH])) \
              src/DruckerPragerCapViscosity/Make/files src/DruckerPragerCapViscosity/Make/options
BINDIR := $(ROOT)/build/bin
SOLVER := $(BINDIR)/bulkStressFoam
SOLVER_SRC := $(filter-out %/lnInclude/%,$(wildcard src/bulkStressFoam/*.[CH] src/bulkStressFoam/*/*.[CH])) \
              src/bulkStressFoam/Make/files src/bulkStressFoam/Make/options
# interFoam with the cell reconstruction written out, started for [solver] name = "interFoam"
TWO_PHASE := $(BINDIR)/bulkInterFoam
TWO_PHASE_SRC := $(wildcard src/bulkInterFoam/*.[CH]) \
              src/bulkInterFoam/Make/files src/bulkInterFoam/Make/options
# the OpenFOAM libraries whose headers it reads beyond setup.sh's lnInclude trees
TWO_PHASE_HEADERS := sampling dynamicFvMesh dynamicMesh surfMesh fileFormats \
              transportModels/interfaceProperties transportModels/twoPhaseMixture \
              transportModels/immiscibleIncompressibleTwoPhaseMixture
TWO_PHASE_LNINCLUDE := $(patsubst %,$(TOOLCHAIN)/src/%/lnInclude,$(TWO_PHASE_HEADERS))

# The compile environment (wmake wants the source tree); running uses /usr/share/openfoam.
WMAKE_ENV := WM_PROJECT_DIR=$(TOOLCHAIN) WM_DIR=$(TOOLCHAIN)/wmake WM_PROJECT=OpenFOAM \
  WM_PROJECT_VERSION=v1912 WM_ARCH=linux64 WM_ARCH_OPTION=64 WM_COMPILER=Gcc \
  WM_COMPILER_TYPE=system WM_PRECISION_OPTION=DP WM_LABEL_SIZE=32 WM_LABEL_OPTION=Int32 \
  WM_COMPILE_OPTION=Opt WM_OPTIONS=linux64GccDPInt32Opt WM_COMPILER_LIB_ARCH=64 \
  WM_NCOMPPROCS=2 FOAM_SRC=$(TOOLCHAIN)/src LIB_SRC=$(TOOLCHAIN)/src FOAM_LIBBIN=/usr/lib \
  FOAM_USER_LIBBIN=$(LIBDIR) FOAM_MPI=dummy PATH=$(TOOLCHAIN)/wmake:$$PATH

.PHONY: setup plugin solver test lint demo bench bench-plugin bench-verification bench-silo bench-transient bench-study bench-filling bench-hopper bench-collapse bench-discharge clean

## setup: install OpenFOAM, its sources (headers, wmake) and .venv; idempotent
setup:
	@bash scripts/setup.sh

$(VENV)/bin/foam-bulk $(TOOLCHAIN)/src/OpenFOAM/lnInclude:
	@bash scripts/setup.sh

## plugin: build the viscosity plug-in into build/lib with wmake libso
plugin: $(PLUGIN)

$(PLUGIN): $(PLUGIN_SRC) | $(TOOLCHAIN)/src/OpenFOAM/lnInclude
	@mkdir -p $(LIBDIR)
	cd src/DruckerPragerCapViscosity && $(WMAKE_ENV) wmake -s libso
	@test -f $(PLUGIN) && echo "plugin: built $(PLUGIN)"

## solver: build foam-bulk's solvers into build/bin with wmake: bulkStressFoam (the filling
## state) and bulkInterFoam (the two-phase silos' interFoam, src/bulkInterFoam)
solver: $(SOLVER) $(TWO_PHASE)

$(SOLVER): $(SOLVER_SRC) | $(TOOLCHAIN)/src/OpenFOAM/lnInclude
	@mkdir -p $(BINDIR)
	cd src/bulkStressFoam && $(WMAKE_ENV) FOAM_USER_APPBIN=$(BINDIR) wmake -s
	@test -x $(SOLVER) && echo "solver: built $(SOLVER)"

$(TWO_PHASE): $(TWO_PHASE_SRC) | $(TOOLCHAIN)/src/OpenFOAM/lnInclude $(TWO_PHASE_LNINCLUDE)
	@mkdir -p $(BINDIR)
	cd src/bulkInterFoam && $(WMAKE_ENV) FOAM_USER_APPBIN=$(BINDIR) wmake -s
	@test -x $(TWO_PHASE) && echo "solver: built $(TWO_PHASE)"

# an OpenFOAM library's lnInclude (its headers in one folder), made by wmake's own tool
$(TWO_PHASE_LNINCLUDE): | $(TOOLCHAIN)/src/OpenFOAM/lnInclude
	@echo "solver: wmakeLnInclude $(patsubst $(TOOLCHAIN)/src/%/lnInclude,%,$@)"
	@cd $(dir $@) && $(WMAKE_ENV) wmakeLnInclude -u . >/dev/null

## demo: fit the example powder, make the paper silo, build the plug-in, run, report
DEMO := $(ROOT)/demo
demo: setup plugin solver
	@mkdir -p $(DEMO)
	$(VENV)/bin/foam-bulk fit cases/example-powder/shear.csv \
	    --compaction cases/example-powder/lambda.csv --rho-s 1400 --lambda-min-stress 1500 \
	    -o $(DEMO)/material.json --plots $(DEMO)/fit
	$(VENV)/bin/foam-bulk make-case cases/paper-silo/scene.toml --material $(DEMO)/material.json \
	    -o $(DEMO)/paper-silo --force
	$(VENV)/bin/foam-bulk run $(DEMO)/paper-silo --clean
	$(VENV)/bin/foam-bulk report $(DEMO)/paper-silo

## test: the whole suite (what CI runs)
test: setup plugin solver
	$(PY) -m pytest -q tests

## lint: ruff and mypy
lint: setup
	$(VENV)/bin/ruff check foam_bulk tests bench
	$(VENV)/bin/mypy

## bench-plugin: time per iteration of our model against OpenFOAM's HerschelBulkley
bench-plugin: setup plugin
	$(PY) bench/bench_plugin.py

## bench-verification: error, iterations and time against nuMax and mesh (minutes)
bench-verification: setup plugin
	$(PY) bench/bench_verification.py

## bench-silo: the paper silo on coarse, medium and fine meshes against Janssen (minutes)
bench-silo: setup plugin
	$(PY) bench/bench_silo.py

## bench-transient: pimpleFoam from the converged discharge at growing time steps (minutes)
bench-transient: setup plugin
	$(PY) bench/bench_transient.py

## bench-study: cost against cells, MPI speed-up, fit with bootstrap (about 15 min)
bench-study: setup plugin
	$(PY) bench/bench_study.py

## bench-filling: the filled paper silo made, run and reported on three meshes, with phi_i 20, 40
## and a cohesionless powder, against Janssen with K = lambda; the discharge's time (5 minutes)
bench-filling: setup plugin solver
	$(PY) bench/bench_filling.py

## bench-hopper: the hopper's mean normal stress against EN 1991-4 section 6, three meshes (minutes)
bench-hopper: setup plugin
	$(PY) bench/bench_hopper.py

## bench-collapse: granular column collapses (a = 0.5 to 8, mu(I) and drucker-prager, 8 cells
## per r0) made, run to rest and reported against Lube et al. 2004's runout (minutes)
bench-collapse: setup plugin solver
	$(PY) bench/bench_collapse.py

## bench-discharge: a silo's gravity discharge as scenes against Beverloo: six outlets, the
## hourglass, hoppers, the cohesive pair (about 30 min, one core); bench/bench_discharge.py
## has the verification case's nuMax and receiver series (about 30 min)
bench-discharge: setup plugin solver
	$(PY) bench/bench_gravity.py

## bench: all benchmarks
bench: bench-plugin bench-verification bench-silo bench-transient bench-study bench-filling \
	bench-hopper bench-collapse bench-discharge

clean:
	rm -rf build/lib build/bin src/DruckerPragerCapViscosity/Make/linux64* src/DruckerPragerCapViscosity/lnInclude \
	    src/bulkStressFoam/Make/linux64* src/bulkInterFoam/Make/linux64*
