"""One VectorEnv or Simulator used from two threads raises or is serialised, never corrupts;
Ctrl-C (SIGINT) stops a run() within 0.1 s of its work, whatever its controller (issue 25)."""
import os
import subprocess
import sys
import textwrap
import threading
import time

import numpy as np
import pytest
from conftest import bits, without_wall_time

import quadforce


def test_a_vector_env_stepped_from_two_threads_raises_and_loses_no_step():
    # A step runs without the GIL (about 0.5 ms for 4096 envs): a second thread's step then
    # would run over the same episodes at once. It raises RuntimeError instead, and every
    # step that returned advanced every episode exactly once.
    n = 4096
    env = quadforce.VectorEnv("paper-force", n, seed=0, set={"duration": 100.0})
    env.reset()
    actions = np.full((n, 4), 2.45)
    done = [0, 0]
    errors = []
    barrier = threading.Barrier(2)
    deadline = time.monotonic() + 10.0

    def work(k):
        barrier.wait()
        while time.monotonic() < deadline and (not errors or sum(done) < 50):
            try:
                env.step(actions)
                done[k] += 1
            except RuntimeError as e:
                errors.append(str(e))

    threads = [threading.Thread(target=work, args=(k,)) for k in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert errors, "two threads stepped one VectorEnv at once for 10 s without a RuntimeError"
    assert "VectorEnv.step: this object is in use by another thread (VectorEnv.step runs there)" in errors[0]
    t = env._core.observations()[:, 0]
    assert np.all(t == t[0]) and t[0] == pytest.approx(sum(done) * 0.001, abs=1e-9)


def test_a_simulator_stepped_from_two_threads_is_serialised():
    # Simulator.step holds the GIL: steps from two threads take turns, each whole.
    sim = quadforce.Simulator("paper-altitude", set={"duration": 100.0})
    per_thread = 2000
    barrier = threading.Barrier(2)

    def work():
        barrier.wait()
        for _ in range(per_thread):
            sim.step([2.5, 2.5, 2.5, 2.5])

    threads = [threading.Thread(target=work) for _ in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    alone = quadforce.Simulator("paper-altitude", set={"duration": 100.0})
    for _ in range(2 * per_thread):
        alone.step([2.5, 2.5, 2.5, 2.5])
    assert sim.time_s == alone.time_s
    assert np.array_equal(sim.state.position_W_m.view(np.uint64), alone.state.position_W_m.view(np.uint64))


# A run of several seconds, interrupted by SIGINT from a timer thread after 0.3 s. It prints
# the CPU time the main thread spent between the signal and the KeyboardInterrupt (the run's
# work after Ctrl-C: unlike wall time, not stretched by a busy machine).
INTERRUPTED_RUN = textwrap.dedent(r"""
    import os, signal, sys, threading, time
    import quadforce

    kind = sys.argv[1]
    if kind == "built-in":  # 20,000 s of paper-force: about 3 s of work
        s, controller = quadforce.load("paper-force", set={"duration": 20000.0, "output.dt": 1.0}), None
    elif kind == "built-in, one sample at the end":  # no sample to look at signals in between
        s, controller = quadforce.load("paper-force", set={"duration": 20000.0, "output.dt": 20000.0}), None
    else:  # 2,000 s, 2 million controller calls: several seconds
        s = quadforce.load("paper-force", set={"duration": 2000.0, "output.dt": 1.0})
        paper = quadforce.PaperController(s)
        controller = paper if kind == "PaperController" else (lambda t, m, r: paper.update(t, m, r))
    main = threading.main_thread().ident
    sent = {}

    def interrupt():
        sent["cpu"] = time.clock_gettime(time.pthread_getcpuclockid(main))
        os.kill(os.getpid(), signal.SIGINT)

    threading.Timer(0.3, interrupt).start()
    try:
        quadforce.run(s, controller=controller)
        print("finished")
    except KeyboardInterrupt:
        print("interrupted", time.thread_time() - sent["cpu"])
""")


@pytest.mark.parametrize("kind", ["built-in", "built-in, one sample at the end", "PaperController",
                                  "Python function"])
def test_ctrl_c_stops_a_run_within_a_tenth_of_a_second_of_its_work(kind):
    p = subprocess.run([sys.executable, "-c", INTERRUPTED_RUN, kind], capture_output=True,
                       text=True, timeout=120, env=dict(os.environ))
    assert p.returncode == 0, p.stderr
    word, *cpu = p.stdout.split()
    assert word == "interrupted", p.stdout
    assert float(cpu[0]) < 0.1, "{} s of work after the SIGINT".format(cpu[0])


def test_a_run_with_samples_far_apart_keeps_the_clis_bits(cli_run):
    # Samples 100 s apart (10^5 ticks): the run looks for signals at the control updates as
    # well, through a controller wrapper; the trajectory and summary are still the CLI's.
    sets = {"duration": 300.0, "output.dt": 100.0}
    cli = cli_run("paper-force", "--set", "duration=300.0", "--set", "output.dt=100.0")
    assert cli.returncode == 0, cli.stderr
    r = quadforce.run("paper-force", set=sets)
    assert len(r.trajectory) == 4
    assert np.array_equal(bits(r.trajectory), bits(cli.trajectory()))
    assert without_wall_time(r.summary) == without_wall_time(cli.summary())
