"""Hardening: concurrency the way users do it, in fmpy.

1. Eight Python threads, each with its own instance of each of the four FMUs (the bumper and the
   ShockPulse source, FMI 2 and FMI 3), 1,000 steps each with inputs and parameters that differ
   per thread: every output of every step is bit-identical to the same instance run alone,
   serially, before. (fmpy's ctypes calls release the GIL, so the FMU calls do run in parallel.)
2. Two threads in the same instance at once: docs/robustness.md promises that the call finding
   the instance busy gets fmiError and that nothing races. The overlap is made certain, not left
   to the scheduler: thread A makes a call that logs (a refused NaN input), and from inside the
   logger callback, while the FMU is still inside A's call, thread B calls the same instance.
"""

import math
import shutil
import struct
import threading
from ctypes import POINTER, byref, c_double, c_int, c_size_t, c_uint32, c_void_p

import fmpy
import pytest
from fmpy.fmi2 import FMU2Slave
from fmpy.fmi3 import FMU3Slave

import conftest

THREADS = 8
STEPS = 1000
H = 1e-4
ERROR = 3

MODELS = {
    # name -> (file name of the FMI 2 FMU, of the FMI 3 FMU)
    "StewartBumper": ("StewartBumper-fmi2.fmu", "StewartBumper-fmi3.fmu"),
    "ShockPulse": ("ShockPulse-fmi2.fmu", "ShockPulse-fmi3.fmu"),
}
KINDS = [(model, version) for model in MODELS for version in (2, 3)]


@pytest.fixture(scope="module")
def unzipped(tmp_path_factory):
    """(model, version) -> (model description, unzip directory) for the four FMUs."""
    conftest._ensure_built()
    out = {}
    for model, version in KINDS:
        path = conftest.fmu_dir() / MODELS[model][version - 2]
        if not path.is_file():
            pytest.fail(f"{path} missing: run `cargo xtask fmu`")
        directory = tmp_path_factory.mktemp(f"{model}-fmi{version}")
        fmpy.extract(str(path), str(directory))
        out[(model, version)] = (fmpy.read_model_description(str(path), validate=False), directory)
    yield out
    for _, directory in out.values():
        shutil.rmtree(directory, ignore_errors=True)


class Instance:
    """One fmpy instance of one FMU, with the value references by name."""

    def __init__(self, unzipped, model, version, name, log=None):
        md, directory = unzipped[(model, version)]
        self.version = version
        self.vr = {v.name: v.valueReference for v in md.modelVariables}
        self.reals = [
            v.valueReference
            for v in md.modelVariables
            if v.type in ("Real", "Float64") and v.causality in ("output", "local", "independent")
        ]
        cls = FMU2Slave if version == 2 else FMU3Slave
        self.fmu = cls(
            guid=md.guid if version == 2 else md.instantiationToken,
            unzipDirectory=str(directory),
            modelIdentifier=md.coSimulation.modelIdentifier,
            instanceName=name,
        )
        if version == 2:
            self.callbacks = conftest.fmi2_callbacks(log)
            self.fmu.instantiate(callbacks=self.callbacks)
            self.fmu.setupExperiment(startTime=0.0)
        else:

            def log3(env, status, category, message):
                if log is not None:
                    log(status, message.decode("utf-8", "replace") if message else "")

            self.fmu.instantiate(logMessage=log3)
        self.fmu.enterInitializationMode()

    def set_real(self, names, values):
        vrs = [self.vr[n] for n in names]
        if self.version == 2:
            self.fmu.setReal(vrs, values)
        else:
            self.fmu.setFloat64(vrs, values)

    def set_int(self, name, value):
        if self.version == 2:
            self.fmu.setInteger([self.vr[name]], [value])
        else:
            self.fmu.setInt32([self.vr[name]], [value])

    def outputs(self):
        if self.version == 2:
            return self.fmu.getReal(self.reals)
        return self.fmu.getFloat64(self.reals)

    def start(self):
        self.fmu.exitInitializationMode()

    def step(self, t):
        self.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=H)

    def free(self):
        self.fmu.terminate()
        self.fmu.freeInstance()


def configure(inst, model, k):
    """Parameters that differ per thread k, set in initialization mode."""
    if model == "StewartBumper":
        inst.set_real(["strut.k"], [30_000.0 + 5_000.0 * k])
        inst.set_int("solver.method", 1 + k % 3)
    else:
        inst.set_real(["p1", "t2"], [1000.0 + 150.0 * k, 0.013 + 0.001 * k])


def bumper_input(k, i):
    """A base acceleration that differs per thread and step: a half-sine on z and x."""
    t = i * H
    s = math.sin(math.pi * t / 0.02) if t < 0.02 else 0.0
    return [2000.0 * s * (1 + 0.1 * k), 0.0, 300.0 * s]


def bits(values):
    return struct.pack(f"<{len(values)}d", *values)


class Run:
    """Steps one instance; `advance(i)` does step i and records every output bit."""

    def __init__(self, unzipped, model, version, k):
        self.model, self.k = model, k
        self.inst = Instance(unzipped, model, version, f"{model}-fmi{version}-{k}")
        configure(self.inst, model, k)
        self.inst.start()
        self.record = [bits(self.inst.outputs())]

    def advance(self, i):
        if self.model == "StewartBumper":
            self.inst.set_real(["base.a.x", "base.a.y", "base.a.z"], bumper_input(self.k, i))
        self.inst.step(i * H)
        self.record.append(bits(self.inst.outputs()))

    def finish(self):
        self.inst.free()
        return self.record


def run_thread(unzipped, k):
    """Thread k: its own instance of each of the four FMUs, stepped interleaved."""
    runs = [Run(unzipped, model, version, k) for model, version in KINDS]
    for i in range(STEPS):
        for run in runs:
            run.advance(i)
    return {(model, version): run.finish() for (model, version), run in zip(KINDS, runs)}


def test_eight_threads_each_with_its_own_instances_match_the_serial_runs(unzipped):
    serial = {}
    for k in range(THREADS):
        for model, version in KINDS:
            run = Run(unzipped, model, version, k)
            for i in range(STEPS):
                run.advance(i)
            serial[(k, model, version)] = run.finish()

    results, errors = {}, []

    def worker(k):
        try:
            results[k] = run_thread(unzipped, k)
        except BaseException as e:  # reported below, with the thread
            errors.append((k, repr(e)))

    threads = [threading.Thread(target=worker, args=(k,)) for k in range(THREADS)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert errors == []
    for k in range(THREADS):
        for model, version in KINDS:
            got, want = results[k][(model, version)], serial[(k, model, version)]
            assert len(got) == STEPS + 1
            # The outputs move (the pulse is inside the 0.1 s run), so equality means something.
            assert len(set(got)) > STEPS // 10, f"thread {k}, {model} FMI {version}: outputs constant"
            first_difference = next((i for i, (a, b) in enumerate(zip(got, want)) if a != b), None)
            assert first_difference is None, (
                f"thread {k}, {model} FMI {version}: step {first_difference} differs from the serial run"
            )
    # The threads did different work (the comparison is not between identical runs).
    assert len({bytes(results[k][("StewartBumper", 2)][-1]) for k in range(THREADS)}) == THREADS


def raw_functions(inst):
    """The instance's library functions by their C names, for the calls fmpy would check."""
    dll = inst.fmu.dll
    if inst.version == 2:
        get = dll.fmi2GetReal
        get.argtypes = [c_void_p, POINTER(c_uint32), c_size_t, POINTER(c_double)]
        set_ = dll.fmi2SetReal
        set_.argtypes = [c_void_p, POINTER(c_uint32), c_size_t, POINTER(c_double)]
        get.restype = set_.restype = c_int
        return (
            lambda vr, out: get(inst.fmu.component, byref(vr), 1, byref(out)),
            lambda vr, value: set_(inst.fmu.component, byref(vr), 1, byref(value)),
        )
    get = dll.fmi3GetFloat64
    get.argtypes = [c_void_p, POINTER(c_uint32), c_size_t, POINTER(c_double), c_size_t]
    set_ = dll.fmi3SetFloat64
    set_.argtypes = [c_void_p, POINTER(c_uint32), c_size_t, POINTER(c_double), c_size_t]
    get.restype = set_.restype = c_int
    return (
        lambda vr, out: get(inst.fmu.component, byref(vr), 1, byref(out), 1),
        lambda vr, value: set_(inst.fmu.component, byref(vr), 1, byref(value), 1),
    )


@pytest.mark.parametrize("model,version", KINDS)
def test_a_second_thread_inside_the_same_instance_is_refused(unzipped, model, version):
    inside, done = threading.Event(), threading.Event()
    seen = {}
    armed = threading.Event()

    def log(status, message):
        # Called by the FMU on thread A while A's call is still inside the instance.
        if armed.is_set() and threading.current_thread().name == "A":
            armed.clear()
            inside.set()
            done.wait(timeout=60)

    inst = Instance(unzipped, model, version, f"{model}-shared", log=log)
    configure(inst, model, 0)
    inst.start()
    get, set_ = raw_functions(inst)
    time_vr = c_uint32(inst.vr["time"])
    # A refused input (NaN on an input of the bumper, any set of ShockPulse's output) logs an
    # error from inside the call.
    target = "base.a.z" if model == "StewartBumper" else "a.z"
    target_vr = c_uint32(inst.vr[target])

    def a():
        armed.set()
        seen["a"] = set_(target_vr, c_double(float("nan")))

    def b():
        if not inside.wait(timeout=60):
            seen["b"] = "A never got inside"
            return
        out = c_double(-1.0)
        seen["b"] = get(time_vr, out)
        seen["b_value"] = out.value
        done.set()

    ta, tb = threading.Thread(target=a, name="A"), threading.Thread(target=b, name="B")
    tb.start()
    ta.start()
    ta.join(timeout=120)
    tb.join(timeout=120)
    assert seen.get("b") == ERROR, f"B's call while A was inside returned {seen.get('b')}"
    assert seen["b_value"] == -1.0, "the refused call wrote its output"
    assert seen.get("a") == ERROR, "A's NaN was not refused"
    # Nothing raced: the instance goes on and gives the same outputs as a fresh one.
    before = inst.outputs()
    inst.step(0.0)
    fresh = Instance(unzipped, model, version, f"{model}-fresh")
    configure(fresh, model, 0)
    fresh.start()
    assert bits(before) == bits(fresh.outputs())
    fresh.step(0.0)
    assert bits(inst.outputs()) == bits(fresh.outputs())
    fresh.free()
    inst.free()
