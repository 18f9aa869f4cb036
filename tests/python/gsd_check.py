"""GSD's own Python package as an independent reader and writer for swirl's GSD tests.

usage: gsd_check.py read FILE        -> JSON of every frame as GSD's hoomd module reads it
       gsd_check.py write FILE       -> writes a two-frame file with gsd.hoomd, prints its JSON
"""
import json
import sys

import gsd.hoomd
import numpy


def frame_json(f):
    p = f.particles
    out = {
        "step": int(f.configuration.step),
        "box": [float(x) for x in f.configuration.box],
        "dimensions": int(f.configuration.dimensions),
        "N": int(p.N),
        "position": p.position.astype(numpy.float64).tolist(),
        "velocity": p.velocity.astype(numpy.float64).tolist(),
        "orientation": p.orientation.astype(numpy.float64).tolist(),
        "diameter": p.diameter.astype(numpy.float64).tolist(),
        "typeid": [int(t) for t in p.typeid],
        "types": list(p.types),
        "log": {k: numpy.asarray(v).astype(numpy.float64).tolist() for k, v in f.log.items()},
    }
    return out


def read(path):
    with gsd.hoomd.open(path, "r") as t:
        return [frame_json(f) for f in t]


def write(path):
    frames = []
    for k in range(2):
        f = gsd.hoomd.Frame()
        f.configuration.step = 1000 * (k + 1)
        f.configuration.box = [12.5, 7.25, 1.0, 0.0, 0.0, 0.0]
        f.configuration.dimensions = 2
        f.particles.N = 3
        f.particles.types = ["A", "ring"]
        f.particles.typeid = [0, 1, 0]
        f.particles.position = [[1.5 + k, -2.25, 0.0], [0.125, 3.0, 0.0], [-4.0, 0.5, 0.0]]
        f.particles.velocity = [[0.5, -0.25, 0.0], [0.0, 1.0, 0.0], [2.0, 0.0, 0.0]]
        half = 0.5 * numpy.array([0.3, -1.2, 2.5])
        f.particles.orientation = numpy.stack(
            [numpy.cos(half), 0 * half, 0 * half, numpy.sin(half)], axis=1
        )
        f.particles.diameter = [2.0, 1.7, 2.3]
        frames.append(f)
    with gsd.hoomd.open(path, "w") as t:
        for f in frames:
            t.append(f)
    return read(path)


if __name__ == "__main__":
    what, path = sys.argv[1], sys.argv[2]
    print(json.dumps(read(path) if what == "read" else write(path)))
