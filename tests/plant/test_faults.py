"""Sensor faults of the plant: seeded encoder noise, freeze and dropout windows."""
import math

import numpy as np
import pytest

from crane_plant_fmu.model import PlantModel, PlantParameters

H = 0.01


def readings(params: PlantParameters, steps=400, u=(6.0, -5.0, -1.5)):
    """(true positions, readings) after every step of an open-loop move, arrays (steps, 5)."""
    model = PlantModel(params)
    model.set_inputs(*u)
    true, meas = [], []
    for k in range(steps):
        model.step(H, k * H)
        true.append(model.s[:5])
        meas.append(model.measurements())
    return np.array(true), np.array(meas), model


def resolution(p):
    return np.array([2 * math.pi * p.R_px, 2 * math.pi * p.R_py, 2 * math.pi * p.R_pl, 2 * math.pi, 2 * math.pi]) / p.encoder_ppr


def test_noise_is_seeded_whole_counts_of_the_declared_sigma():
    p = PlantParameters.paper(encoder_noise=2.0, noise_seed=7)
    true, meas, model = readings(p)
    res = resolution(p)
    counts = (meas - np.array(model.origin)) / res
    assert np.allclose(counts, np.round(counts), atol=1e-6)
    error = (meas - true) / res
    # rounding adds a uniform 1/12 count^2 to the Gaussian's variance
    assert np.std(error) == pytest.approx(math.sqrt(4.0 + 1 / 12), rel=0.05)
    again = readings(p)[1]
    other = readings(PlantParameters.paper(encoder_noise=2.0, noise_seed=8))[1]
    assert np.array_equal(meas, again) and not np.array_equal(meas, other)
    clean = readings(PlantParameters.paper())[1]
    assert np.abs((clean - true) / res).max() <= 0.5 + 1e-9


def test_freeze_holds_the_readings_then_resumes():
    p = PlantParameters.paper(sensor_fault=1, sensor_fault_start=1.0, sensor_fault_end=2.0)
    true, meas, _ = readings(p)
    clean = readings(PlantParameters.paper())[1]
    t = (np.arange(len(meas)) + 1) * H
    inside = (t >= 1.0 - 1e-9) & (t < 2.0 - 1e-9)
    first = np.argmax(inside)
    assert np.all(meas[inside] == meas[first]) and np.all(meas[first] == clean[first])
    assert np.array_equal(meas[~inside], clean[~inside])
    assert np.abs(true[inside][-1] - true[first]).max() > 1e-3     # the crane moved meanwhile


def test_dropout_keeps_the_motion_it_missed_as_an_offset():
    p = PlantParameters.paper(sensor_fault=2, sensor_fault_start=1.0, sensor_fault_end=2.0)
    true, meas, _ = readings(p)
    clean = readings(PlantParameters.paper())[1]
    t = (np.arange(len(meas)) + 1) * H
    inside = (t >= 1.0 - 1e-9) & (t < 2.0 - 1e-9)
    first, after = np.argmax(inside), np.argmax(t >= 2.0 - 1e-9)
    missed = clean[after] - meas[after - 1]
    assert np.abs(missed[:2]).max() > 1e-3
    np.testing.assert_allclose(meas[after:], clean[after:] - missed, atol=1e-12)
    assert np.array_equal(meas[:first], clean[:first])
