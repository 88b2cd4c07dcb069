#!/usr/bin/env python3
"""OpenSim 4.6 as peer for model-tool's tests: muscle lengths and moment arms at given poses.

usage: measure.py MODEL.osim POSES.csv [HINTS.csv] > OUT.csv
       measure.py --equilibrium A MODEL.osim POSES.csv > OUT.csv

POSES.csv: a header of coordinate names, one row per pose (rad). Coordinates are set as given
(no assembly), the state is realized to Position, and for every muscle the path length and
computeMomentArm for every coordinate (OpenSim's sign, r = -dL/dq) are printed as
  pose,muscle,length,status,ma_<coordinate>...,fd_<coordinate>...
where fd_ is -dL/dq by central differences (h = 1e-6) in OpenSim itself.
HINTS.csv (pose,muscle,x,y,z[,obstacle]) sets a Scholz2015 path obstacle's contact hint (obstacle
frame; obstacle index 0 when not given) before each pose, so that OpenSim looks for the cable on
the same side as the path it is compared with.
OpenSim prints its log on stdout, so the CSV goes to the original stdout after fd 1 is moved to
stderr. A pose whose path cannot be computed gives a row of `nan` with `error` in `status`.
"""
import csv
import math
import os
import sys


def central_difference(model, state, coords, name, row, header, muscle, h=1e-6):
    """-dL/dq by central differences, each side warm-started from the pose's own path."""
    c = coords.get(name)
    q = c.getValue(state)
    lengths = []
    for dq in (h, -h):
        c.setValue(state, q + dq, False)
        model.realizePosition(state)
        lengths.append(muscle.getLength(state))
    c.setValue(state, q, False)
    model.realizePosition(state)
    return -(lengths[0] - lengths[1]) / (2 * h)


def equilibrium(activation, model_path, poses_path, out_fd):
    """Per pose and muscle: musculotendon length, fibre length and tendon force after
    Muscle::computeEquilibrium at activation A (Thelen clamps it to at least 0.01)."""
    import opensim as osim

    osim.Logger.setLevelString("error")
    model = osim.Model(model_path)
    state = model.initSystem()
    coords = model.getCoordinateSet()
    muscles = model.getMuscles()
    with open(poses_path, newline="") as f:
        rows = list(csv.reader(f))
    header, rows = rows[0], rows[1:]
    out = os.fdopen(out_fd, "w")
    w = csv.writer(out, lineterminator="\n")
    w.writerow(["pose", "muscle", "length", "fiber_length", "tendon_force"])
    for k, row in enumerate(rows):
        for name, value in zip(header, row):
            coords.get(name).setValue(state, float(value), False)
            coords.get(name).setSpeedValue(state, 0.0)
        model.realizePosition(state)
        for i in range(muscles.getSize()):
            m = muscles.get(i)
            m.setActivation(state, activation)
            m.computeEquilibrium(state)
        model.realizeDynamics(state)
        for i in range(muscles.getSize()):
            m = muscles.get(i)
            w.writerow([k, m.getName(), repr(m.getLength(state)), repr(m.getFiberLength(state)), repr(m.getTendonForce(state))])
    out.flush()


def main():
    if sys.argv[1] == "--equilibrium":
        sys.stdout.flush()
        out_fd = os.dup(1)
        os.dup2(2, 1)
        return equilibrium(float(sys.argv[2]), sys.argv[3], sys.argv[4], out_fd)
    model_path, poses_path = sys.argv[1], sys.argv[2]
    hints = {}
    if len(sys.argv) > 3:
        with open(sys.argv[3], newline="") as f:
            for r in list(csv.reader(f))[1:]:
                obstacle = int(r[5]) if len(r) > 5 else 0
                hints.setdefault(int(r[0]), []).append((r[1], float(r[2]), float(r[3]), float(r[4]), obstacle))
    sys.stdout.flush()
    out_fd = os.dup(1)
    os.dup2(2, 1)
    import opensim as osim

    osim.Logger.setLevelString("error")
    model = osim.Model(model_path)
    model.finalizeConnections()
    coords = model.getCoordinateSet()
    names = [coords.get(i).getName() for i in range(coords.getSize())]
    muscles = model.getMuscles()
    with open(poses_path, newline="") as f:
        rows = list(csv.reader(f))
    header, rows = rows[0], rows[1:]
    out = os.fdopen(out_fd, "w")
    w = csv.writer(out, lineterminator="\n")
    w.writerow(["pose", "muscle", "length", "status"] + ["ma_" + n for n in names] + ["fd_" + n for n in names])
    for k, row in enumerate(rows):
        # A fresh state per pose: Scholz2015 paths warm-start from the previous solution, so
        # each pose starts from the contact hint and the result depends on the pose only.
        for muscle, x, y, z, obstacle in hints.get(k, []):
            c = model.updComponent("/forceset/%s/path/obstacle_%d" % (muscle, obstacle))
            osim.Scholz2015GeometryPathObstacle.safeDownCast(c).set_contact_hint(osim.Vec3(x, y, z))
        # The cable's first solve, from the hint, happens in initSystem at the coordinates'
        # defaults: make those the pose, or the hint applies at another pose and the pose is
        # reached by warm-starting from there.
        for name, value in zip(header, row):
            coords.get(name).setDefaultValue(float(value))
        try:
            state = model.initSystem()
        except Exception:  # the cable cannot start from the hint
            for i in range(muscles.getSize()):
                w.writerow([k, muscles.get(i).getName(), "nan", "error"] + ["nan"] * len(names))
            continue
        for name, value in zip(header, row):
            coords.get(name).setValue(state, float(value), False)
        try:
            model.realizePosition(state)
            ok = True
        except Exception:  # a path that cannot be solved at this pose
            ok = False
        for i in range(muscles.getSize()):
            m = muscles.get(i)
            try:
                if not ok:
                    raise RuntimeError("realize")
                length = m.getLength(state)
                fds = [central_difference(model, state, coords, n, row, header, m) for n in names]
                mas = [m.computeMomentArm(state, coords.get(n)) for n in names]
                status = "ok"
            except Exception:
                length, mas, fds, status = math.nan, [math.nan] * len(names), [math.nan] * len(names), "error"
            w.writerow([k, m.getName(), repr(length), status] + [repr(x) for x in mas] + [repr(x) for x in fds])
    out.flush()


if __name__ == "__main__":
    main()
