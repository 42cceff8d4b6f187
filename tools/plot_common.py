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
import pickle
import shutil
import signal
import tempfile


class PlotError(Exception):
    """A user-facing error: printed as `quadforce: error: MESSAGE`."""


class WorkerError(Exception):
    """An exception raised in a copy of a Team, raised again in the parent: `kind` is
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


def import_plotting(advice, pyplot=True):
    """(numpy, matplotlib, matplotlib.pyplot) with the Agg backend; without them a PlotError
    naming the interpreter (the one chosen by quadforce, QUADFORCE_PLOT_PYTHON, and the one
    running where a wrapper started another) and `advice`, what to install. With
    pyplot=False, pyplot is not imported (None in its place): a script that makes its figures
    with matplotlib.figure.Figure saves that import's time."""
    try:
        import numpy as np
        import matplotlib
        matplotlib.use("Agg")
        plt = None
        if pyplot:
            import matplotlib.pyplot as plt
    except ImportError as e:
        interpreter = os.environ.get("QUADFORCE_PLOT_PYTHON") or sys.executable or "python3"
        running = "" if os.path.realpath(interpreter) == os.path.realpath(sys.executable or "") \
            else f" (running {sys.executable})"
        raise PlotError(f"{interpreter}{running} cannot import numpy and matplotlib: {e}. "
                        f"{advice}") from None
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


class Team:
    """This process and forked copies of it, one per idle CPU (idle_cpus), forked at once,
    before the imports: each process then imports numpy and matplotlib, reads the data and
    works out the figures itself, side by side with the others, and draws every n-th figure
    (gather). A copy forked after the imports would share their memory, copy on write, and
    copy each page that it then writes: on this VM those faults cost more than importing
    again on the other CPU. The copies print nothing and write no file; their results come
    back pickled through a pipe, and are the same bytes as drawn in one process (the figures
    share no state). Use: team = Team(); team.run(work), where work calls team.gather(...)
    once; in a copy, run and gather never return (the copy leaves by os._exit)."""

    def __init__(self):
        self.size = idle_cpus() if hasattr(os, "fork") else 1
        self.rank = 0
        self.children = []  # (read end of the pipe, pid, rank)
        self.write_fd = None
        if self.size < 2:
            return
        sys.stdout.flush()
        sys.stderr.flush()
        try:
            for rank in range(1, self.size):
                read_fd, write_fd = os.pipe()
                pid = os.fork()
                if pid == 0:
                    os.close(read_fd)
                    for fd, _, _ in self.children:
                        os.close(fd)
                    self.rank, self.children, self.write_fd = rank, [], write_fd
                    return
                os.close(write_fd)
                self.children.append((read_fd, pid, rank))
        except BaseException:
            _stop(self.children)
            raise

    def run(self, work):
        """work()'s result here; in a copy, work() up to its gather, or its failure sent."""
        if self.rank == 0:
            try:
                return work()
            finally:
                _stop(self.children)
        try:
            work()
            outcome = ("error", "RuntimeError", "a drawing process did not gather")
        except KeyboardInterrupt:
            os._exit(130)
        except PlotError as e:
            outcome = ("plot", str(e))
        except BaseException as e:  # noqa: BLE001 -- said by the parent as run_main would
            outcome = ("error", type(e).__name__, str(e))
        self._send(("failed", outcome))

    def gather(self, function, count):
        """[function(i) for i in range(count)], each process computing every n-th i (its
        rank's); here all of them, in order, with the first failure (by i) raised as in one
        process: a PlotError as itself, Ctrl-C as KeyboardInterrupt, anything else from a copy
        as a WorkerError of the same name and message."""
        mine = range(self.rank, count, self.size)
        results, failure = [None] * count, None
        for i in mine:
            try:
                results[i] = function(i)
            except KeyboardInterrupt:
                if self.rank:
                    os._exit(130)
                raise
            except PlotError as e:
                failure = (i, ("plot", str(e)))
                break
            except Exception as e:
                failure = (i, ("raise", e) if self.rank == 0 else
                           ("error", type(e).__name__, str(e)))
                break
        if self.rank:
            self._send(("ok", {i: results[i] for i in mine if failure is None or i < failure[0]},
                        failure))
        failures = [failure] if failure else []
        while self.children:
            read_fd, pid, rank = self.children[0]
            with os.fdopen(read_fd, "rb") as pipe:
                self.children.pop(0)
                data = pipe.read()
            _, status = os.waitpid(pid, 0)
            outcome = _forked_outcome(data, status)
            first = next(iter(range(rank, count, self.size)), count)
            if outcome[0] == "ok":
                for i, result in outcome[1].items():
                    results[i] = result
                if outcome[2] is not None:
                    failures.append(outcome[2])
            elif outcome[0] == "failed":
                failures.append((first, outcome[1]))
            else:
                failures.append((first, outcome))
        return _results_or_raise(results, failures)

    def _send(self, outcome):
        """A copy's outcome pickled into its pipe; then os._exit (no cleanup of the parent's:
        its buffers, atexit handlers, files)."""
        status = 0
        try:
            data = pickle.dumps(outcome, protocol=pickle.HIGHEST_PROTOCOL)
            with os.fdopen(self.write_fd, "wb") as pipe:
                pipe.write(data)
        except KeyboardInterrupt:
            status = 130
        except BaseException:  # noqa: BLE001 -- the parent reports a copy that gave nothing
            status = 1
        finally:
            os._exit(status)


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


def _forked_outcome(data, status):
    """What a copy of a Team sent: ("ok", {i: result}, (i, failure) or None), ("failed",
    failure), or else how it ended, as ("interrupted",) or ("error", kind, message)."""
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
