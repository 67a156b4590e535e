"""The FMI 2.0 builds' error semantics in FMI 3.0: a refusal is fmi3Error with a log line, never a lost instance."""
import pytest

from orchestration.cosim.fmu import ERROR, OK, FmuInstance


@pytest.fixture
def controller3(build3):
    inst = FmuInstance(build3("controller"), "controller")
    yield inst
    inst.close()


def test_a_parameter_out_of_range_is_refused_naming_it_and_its_range(controller3):
    inst = controller3
    inst.enter_initialization(0.0)
    assert inst.status_of("setFloat64", [inst.vr("T_s")], [-0.01]) == ERROR
    assert inst.last_message() == "T_s = -0.01 is outside its valid range (0, inf) s"
    assert inst.get("T_s") == 0.01                     # not stored
    assert inst.status_of("setFloat64", [inst.vr("T_s")], [0.02]) == OK
    inst.exit_initialization(0.0)
    assert inst.get("T_s") == 0.02


def test_a_refused_step_changes_nothing_and_the_instance_goes_on(controller3):
    inst = controller3
    inst.initialize(0.0)
    inst.set(theta_x_meas=2.0)                         # outside (-pi/2, pi/2): stored, refused at the step
    assert inst.status_of("doStep", 0.0, 0.01) == ERROR
    assert inst.last_message().startswith("t = 0 s: doStep refused, nothing changed: theta_x_meas = 2 is outside "
                                          "its valid range (-pi/2, pi/2) rad")
    inst.set(theta_x_meas=0.0, x_ref=0.1)
    assert inst.status_of("doStep", 0.0, 0.01) == OK
    assert inst.get("u_x") == 24.0                     # clipped at u_max: the step ran


def test_a_step_the_model_refuses_puts_it_in_error_until_a_reset(controller3):
    inst = controller3
    inst.initialize(0.0)
    assert inst.status_of("doStep", float("inf"), 0.01) == ERROR
    assert "not a finite time" in inst.last_message()
    assert inst.status_of("doStep", 0.0, 0.01) == ERROR
    assert inst.last_message().startswith("instance is in error since: t = inf s:")
    inst.reset()
    inst.initialize(0.0)
    assert inst.status_of("doStep", 0.0, 0.01) == OK


@pytest.mark.parametrize("call, args", [("getFloat64", ([10_000],)), ("getInt64", ([0],)),
                                        ("setInt32", ([0], [1])), ("getBoolean", ([0],))])
def test_a_wrong_reference_or_type_is_an_error_not_an_exception_in_the_host(controller3, call, args):
    inst = controller3
    inst.initialize(0.0)
    assert inst.status_of(call, *args) == ERROR
    assert inst.errors()                                # a line saying why
    assert inst.status_of("doStep", 0.0, 0.01) == OK    # the Python instance is still there


def test_a_logged_error_reaches_the_host_with_logging_off(build3):
    inst = FmuInstance(build3("plant"), "plant", instantiate=False)
    try:
        inst.fmu.instantiate(loggingOn=False, logMessage=inst._logger3)
        inst.instantiated = True
        inst.enter_initialization(0.0)
        assert inst.status_of("setFloat64", [inst.vr("m")], [-1.0]) == ERROR
        assert "m = -1 is outside its valid range" in inst.last_message()
    finally:
        inst.close()


def test_the_start_time_reaches_the_model(build, build3):
    """pythonfmu3 drops fmi3EnterInitializationMode's start time; the shim hands it over.

    The plant's encoders freeze in a fault window given in absolute time: started at t0 = 1 s
    inside the window, both builds hold the same readings, which a start at 0 would not.
    """
    fault = dict(sensor_fault=1, sensor_fault_start=1.0, sensor_fault_end=1.05, x0=0.05)
    readings = {}
    for version, path in (("2", build("plant")), ("3", build3("plant"))):
        inst = FmuInstance(path, "plant")
        try:
            inst.initialize(1.0, **fault)
            inst.set(u_x=5.0)
            rows = []
            for k in range(8):
                assert inst.status_of("doStep", 1.0 + 0.01 * k, 0.01) == OK
                rows.append((inst.get("x"), inst.get("x_meas")))
            readings[version] = rows
        finally:
            inst.close()
    assert readings["3"] == readings["2"]
    assert readings["2"][0][1] == readings["2"][3][1] != readings["2"][7][1]   # held in the window only


def test_a_host_cannot_set_the_independent_variable_and_reads_the_time(controller3):
    inst = controller3
    inst.initialize(0.0)
    time_vr = inst.variables["time"].valueReference
    assert inst.status_of("setFloat64", [time_vr], [3.0]) == ERROR
    assert inst.last_message() == "time is the independent variable: a host cannot set it"
    # a get of it answers the instance's time (the ecos command-line tool reads every variable at
    # once): the start time, then the end of each step that succeeded
    assert inst.fmu.getFloat64([time_vr]) == [0.0]
    assert inst.status_of("doStep", 0.0, 0.01) == OK
    assert inst.fmu.getFloat64([inst.vr("u_x"), time_vr, inst.vr("u_y")]) == [inst.get("u_x"), 0.01,
                                                                              inst.get("u_y")]
    assert not [m for m in inst.errors() if "not Float64" in m]


def test_an_fmu_whose_code_cannot_be_imported_fails_to_instantiate_and_the_host_goes_on(build3, tmp_path):
    """pythonfmu3's binary would crash the host on an entry module that fails to import."""
    import subprocess
    import sys

    script = tmp_path / "host.py"
    script.write_text(
        "import sys\n"
        "sys.modules['cranefmi3'] = None      # what a missing or mismatched shared package does\n"
        "from orchestration.cosim.fmu import FmuInstance\n"
        f"inst = FmuInstance({str(build3('plant'))!r}, 'plant', instantiate=False)\n"
        "try:\n"
        "    inst.instantiate()\n"
        "except Exception as err:\n"
        "    print('refused:', err)\n"
        "print(inst.messages)\n"
        "inst.close()\n")
    done = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr[-2000:]
    assert "refused: Failed to instantiate FMU" in done.stdout, done.stdout
    assert "CranePlant cannot start: ModuleNotFoundError: import of cranefmi3" in done.stdout, done.stdout  # why
