# What the plot scripts of tools/ (plot_runs.py, plot_sweep.py, plot_tune.py) share: the
# user-facing error, the argument parser, importing and styling matplotlib, writing the
# figures (staged, then published) and the `__main__` wrapper.
#
# Two ways in, the same code: the quadforce binary embeds this file's text before each
# script's (cmake/embed_text.cmake -DPREFIX, quadforce_embed_script in
# src/quadforce/cli/CMakeLists.txt), so that `PYTHON -c <text>` is one self-contained program;
# a script run by itself from tools/ imports this file as the module plot_common. So no
# module docstring here (it would take the script's place in the embedded text), and nothing
# in here may refer to a script's own globals: what differs comes in as an argument.

import os
import sys

if sys.argv and sys.argv[0] == "-c":
    # Run as `python -c`: do not import modules from the current directory. First, before
    # any import that a file there could shadow (os and sys are loaded with the interpreter).
    sys.path = [p for p in sys.path if p not in ("", os.getcwd())]

import argparse
import gc
import pickle
import shutil
import signal
import tempfile


class PlotError(Exception):
    """A user-facing error: printed as `quadforce: error: MESSAGE`."""


class WorkerError(Exception):
    """An exception raised in a process of map_forked, raised again in the parent: `kind` is
    the name of its type there (run_main says it as it would have said the exception)."""

    def __init__(self, kind, message):
        super().__init__(message)
        self.kind = kind


class Parser(argparse.ArgumentParser):
    """Usage errors in quadforce's form: the usage, then `quadforce: error: ...`, status 2."""

    def error(self, message):
        self.print_usage(sys.stderr)
        sys.stderr.write(f"quadforce: error: {message}\n")
        sys.exit(2)


def import_plotting(advice, pyplot=True, after_numpy=None):
    """(numpy, matplotlib, matplotlib.pyplot) with the Agg backend; without them a PlotError
    naming the interpreter (the one chosen by quadforce, QUADFORCE_PLOT_PYTHON, and the one
    running where a wrapper started another) and `advice`, what to install. With
    pyplot=False, pyplot is not imported (None in its place): a script that makes its figures
    with matplotlib.figure.Figure saves that import's time. after_numpy(numpy), if given, is
    called between the two imports (to start reading the data meanwhile: start_forked)."""
    def missing(e):
        interpreter = os.environ.get("QUADFORCE_PLOT_PYTHON") or sys.executable or "python3"
        running = "" if os.path.realpath(interpreter) == os.path.realpath(sys.executable or "") \
            else f" (running {sys.executable})"
        return PlotError(f"{interpreter}{running} cannot import numpy and matplotlib: {e}. "
                         f"{advice}")
    try:
        import numpy as np
    except ImportError as e:
        raise missing(e) from None
    if after_numpy is not None:
        after_numpy(np)
    try:
        import matplotlib
        matplotlib.use("Agg")
        plt = None
        if pyplot:
            import matplotlib.pyplot as plt
    except ImportError as e:
        raise missing(e) from None
    return np, matplotlib, plt


# rcParams every script sets (the rest of matplotlib's defaults are the same everywhere, as
# style_matplotlib starts from rcdefaults).
BASE_STYLE = {
    "font.family": "DejaVu Sans",
    "font.size": 10,
    "legend.fontsize": 8.5,
    "svg.fonttype": "none",  # text stays text: searchable and editable
    "path.simplify": True,
}
# The figures of runs and sweeps: 150 dpi, smaller ticks, legends over data readable.
LABEL_STYLE = {
    "figure.dpi": 150,
    "savefig.dpi": 150,
    "axes.labelsize": 10,
    "xtick.labelsize": 9,
    "ytick.labelsize": 9,
    "legend.framealpha": 0.9,
    "mathtext.default": "regular",
}
# A light grid on every axes (runs, tune).
GRID_STYLE = {"axes.grid": True, "grid.linewidth": 0.5, "grid.alpha": 0.4}


def style_matplotlib(matplotlib, hashsalt, *styles):
    """matplotlib's defaults (any matplotlibrc ignored: the same figures everywhere), then
    BASE_STYLE, each of `styles` in order, and svg.hashsalt (the SVG's ids: fixed, so the same
    data gives the same bytes)."""
    matplotlib.rcdefaults()
    settings = dict(BASE_STYLE)
    for style in styles:
        settings.update(style)
    settings["svg.hashsalt"] = hashsalt
    matplotlib.rcParams.update(settings)


def write_staged(stage, files):
    """Each (name, bytes) of `files` into the existing directory `stage`."""
    for name, data in files:
        with open(os.path.join(stage, name), "wb") as f:
            f.write(data)


def write_outputs(out_dir, files):
    """Run by itself: all files into a staging directory inside out_dir (so on its file
    system), then moved into place one rename each. A failure removes the staging directory
    and the directories made here. (`quadforce plot` does this itself, with a lock and the
    manifest of docs/outputs.md; the script then only writes into its staging directory.)"""
    if os.path.exists(out_dir) and not os.path.isdir(out_dir):
        raise PlotError(f"{out_dir}: exists and is not a directory")
    target = os.path.abspath(out_dir)
    created = []  # the directories made here, outermost first
    missing = target
    while not os.path.exists(missing):
        created.insert(0, missing)
        missing = os.path.dirname(missing)
    stage = None
    try:
        for d in created:
            os.mkdir(d)
        stage = tempfile.mkdtemp(prefix=".plot-staging-", dir=target)
        write_staged(stage, files)
        for name, _ in files:
            os.replace(os.path.join(stage, name), os.path.join(target, name))
    except OSError as e:
        if stage is not None:
            shutil.rmtree(stage, ignore_errors=True)
            stage = None
        for d in reversed(created):
            try:
                os.rmdir(d)
            except OSError:
                break
        raise PlotError(f"{out_dir}: cannot write the figures: {e.strerror or e}") from None
    finally:
        if stage is not None:
            shutil.rmtree(stage, ignore_errors=True)


def publish(files, stage, out_dir):
    """With `stage` (from quadforce, which publishes the files and says so): the files into
    it, a failure named by out_dir, the directory the user asked for. Without: write_outputs
    into out_dir, and a `wrote PATH` line per file."""
    if stage:
        try:
            write_staged(stage, files)
        except OSError as e:
            raise PlotError(f"{out_dir}: cannot write the figures: {e.strerror or e}") from None
        return
    write_outputs(out_dir, files)
    for name, _ in files:
        print(f"wrote {os.path.join(out_dir, name)}")


def cpu_count():
    """The CPUs this process may run on."""
    try:
        return len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        return os.cpu_count() or 1


def idle_cpus():
    """How many processes may draw side by side now: the CPUs this process may run on, less
    the tasks that other programs keep running on them at this moment (/proc/stat's
    procs_running counts this process too), at least 1. Forked processes cost more CPU in
    all (each copies the memory it writes, and warms its caches), which pays off only on a
    CPU that would otherwise idle: on a busy machine drawing in one process is faster. What
    is drawn does not depend on it (the same bytes either way). QUADFORCE_PLOT_JOBS=N, a
    positive integer, sets it (the tests draw with 1 and with 2)."""
    jobs = os.environ.get("QUADFORCE_PLOT_JOBS")
    if jobs:
        if not jobs.isdigit() or int(jobs) < 1:
            raise PlotError(f"QUADFORCE_PLOT_JOBS: expected a positive integer, got '{jobs}'")
        return int(jobs)
    cpus = cpu_count()
    try:
        with open("/proc/stat", encoding="ascii") as f:
            running = next(int(line.split()[1]) for line in f if line.startswith("procs_running "))
    except (OSError, ValueError, IndexError, StopIteration):
        return cpus
    return max(1, min(cpus, cpus - (running - 1)))


def map_forked(function, items):
    """[function(item) for item in items], computed by as many processes as there are idle
    CPUs (idle_cpus): this one and forked ones, each taking every n-th item (the figures of
    one call drawn side by side, after this process has imported matplotlib and loaded the
    data, which the forked ones share copy on write; each process pays matplotlib's
    first-drawing costs once, so there are no more processes than CPUs). A forked process's
    results come back pickled through a pipe; they are the same bytes as drawn in one
    process (the figures share no state). The first item's exception in `items` order is
    raised, as in one process: a PlotError as itself, Ctrl-C as KeyboardInterrupt, anything
    else from a forked process as a WorkerError of the same name and message. One idle CPU,
    one item or no os.fork: all here."""
    items = list(items)
    workers = min(idle_cpus(), len(items))
    if workers < 2 or not hasattr(os, "fork"):
        return [function(item) for item in items]
    groups = [list(range(w, len(items), workers)) for w in range(workers)]
    results = [None] * len(items)
    failures = []  # (index, outcome) of each process's first failure
    children = _fork_children(function, items, groups[1:])
    try:
        for i in groups[0]:
            try:
                results[i] = function(items[i])
            except PlotError as e:
                failures.append((i, ("plot", str(e))))
                break
            except Exception as e:
                failures.append((i, ("raise", e)))
                break
        _collect(children, results, failures)
    finally:
        _stop(children)
    return _results_or_raise(results, failures)


def start_forked(function, items):
    """Starts [function(item) for item in items] in forked processes, at most one per idle
    CPU, each taking every n-th item, and returns a function that waits for them and returns
    the results, raising the first item's exception as map_forked does: this process meanwhile
    does something else (imports matplotlib while the data is read). One idle CPU or no fork:
    the items are computed when that function is called, in this process, so that what fails
    first fails as it would in one process. The returned function must be called (in a
    `try`), or the processes given to stop_forked."""
    items = list(items)
    idle = idle_cpus()
    workers = min(idle, len(items))
    if idle < 2 or not hasattr(os, "fork"):
        def here():
            return [function(item) for item in items]
        here.children = []
        return here
    groups = [list(range(w, len(items), workers)) for w in range(workers)]
    children = _fork_children(function, items, groups)

    def wait():
        results = [None] * len(items)
        failures = []
        try:
            _collect(children, results, failures)
        finally:
            _stop(children)
        return _results_or_raise(results, failures)
    wait.children = children
    return wait


def stop_forked(wait):
    """Stops and reaps the processes of start_forked's `wait` that is not to be called."""
    _stop(wait.children)


def _fork_children(function, items, groups):
    """One forked process per group of item indices: [(read end of its pipe, pid, group)]."""
    sys.stdout.flush()
    sys.stderr.flush()
    children = []
    try:
        for group in groups:
            read_fd, write_fd = os.pipe()
            pid = os.fork()
            if pid == 0:  # the child: never returns
                os.close(read_fd)
                _forked_child(function, [items[i] for i in group], write_fd)
            os.close(write_fd)
            children.append((read_fd, pid, group))
    except BaseException:
        _stop(children)
        raise
    return children


def _collect(children, results, failures):
    """Each child's results into `results`, its first failure into `failures`, in turn (a
    child writes to its own pipe only, so reading them one after the other cannot block)."""
    while children:
        read_fd, pid, group = children[0]
        with os.fdopen(read_fd, "rb") as pipe:
            children.pop(0)
            data = pipe.read()
        _, status = os.waitpid(pid, 0)
        outcome = _forked_outcome(data, status)
        if outcome[0] == "ok":
            for i, result in zip(group, outcome[1]):
                results[i] = result
            if len(outcome[1]) < len(group):
                failures.append((group[len(outcome[1])], outcome[2]))
        else:
            failures.append((group[0], outcome))


def _stop(children):
    """The children left (Ctrl-C, a failure here) stopped and reaped."""
    while children:
        read_fd, pid, _ = children.pop()
        try:
            os.kill(pid, signal.SIGTERM)
            os.waitpid(pid, 0)
        except OSError:
            pass
        os.close(read_fd)


def _results_or_raise(results, failures):
    if failures:
        failure = min(failures, key=lambda f: f[0])[1]
        if failure[0] == "raise":
            raise failure[1]
        if failure[0] == "interrupted":
            raise KeyboardInterrupt
        if failure[0] == "plot":
            raise PlotError(failure[1])
        raise WorkerError(failure[1], failure[2])
    return results


def _forked_child(function, items, fd):
    """A forked process of map_forked: ("ok", [function(item)...], failure) pickled into the
    pipe fd, the results up to the first item that failed and how it failed (None if none);
    then os._exit (no cleanup of the parent's: its buffers, atexit handlers, files)."""
    status = 0
    try:
        results, failure = [], None
        try:
            for item in items:
                results.append(function(item))
        except KeyboardInterrupt:
            os._exit(130)
        except PlotError as e:
            failure = ("plot", str(e))
        except BaseException as e:  # noqa: BLE001 -- said by the parent as run_main would
            failure = ("error", type(e).__name__, str(e))
        data = pickle.dumps(("ok", results, failure), protocol=pickle.HIGHEST_PROTOCOL)
        with os.fdopen(fd, "wb") as pipe:
            pipe.write(data)
    except KeyboardInterrupt:
        status = 130
    except BaseException:  # noqa: BLE001 -- the parent reports a process that gave nothing
        status = 1
    finally:
        os._exit(status)


def _forked_outcome(data, status):
    """What a process of map_forked gave: ("ok", results, failure or None), or its failure as
    ("interrupted",) or ("error", kind, message)."""
    if os.WIFSIGNALED(status) and os.WTERMSIG(status) == signal.SIGINT or \
            os.WIFEXITED(status) and os.WEXITSTATUS(status) == 130:
        return ("interrupted",)
    if data and os.WIFEXITED(status) and os.WEXITSTATUS(status) == 0:
        try:
            return pickle.loads(data)
        except Exception as e:  # noqa: BLE001
            return ("error", type(e).__name__, f"a drawing process's result: {e}")
    how = f"signal {os.WTERMSIG(status)}" if os.WIFSIGNALED(status) \
        else f"status {os.WEXITSTATUS(status)}"
    return ("error", "ChildProcessError", f"a drawing process ended with {how} and no result")


def run_main(main, failure="plotting failed"):
    """The scripts' `__main__`: exit with main(ARGS)'s status; a PlotError printed as
    `quadforce: error: ...`, status 1; Ctrl-C 130; any other exception (a bug, or data the
    script did not foresee) said briefly after `failure`, status 1. A main that returns leaves
    by os._exit, once stdout and stderr are flushed: its files are written and closed, and the
    interpreter's teardown (freeing matplotlib's and numpy's objects one by one) took about
    0.1 s of every call."""
    try:
        status = main(sys.argv[1:])
    except PlotError as e:
        sys.stderr.write(f"quadforce: error: {e}\n")
        sys.exit(1)
    except KeyboardInterrupt:
        sys.exit(130)
    except Exception as e:
        kind = e.kind if isinstance(e, WorkerError) else type(e).__name__
        sys.stderr.write(f"quadforce: error: {failure}: {kind}: {e}\n")
        sys.exit(1)
    try:
        sys.stdout.flush()
        sys.stderr.flush()
    except OSError:
        os._exit(120)  # what the interpreter exits with when it cannot flush stdout
    os._exit(status or 0)
