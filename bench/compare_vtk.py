#!/usr/bin/python3
"""photic vs VTK 9.1: the same scene, the same mesh file, the same camera and transfer
function, rendered by photic and by VTK's three unstructured-grid volume mappers; prints
the re-render times, their ratios and the RMSE of each VTK image against photic's.

Run it through bench/run_vtk_compare.sh (installs what is missing, starts xvfb-run). Needs
Debian's VTK bindings, so /usr/bin/python3, not the pyenv python3 on the PATH.

  compare_vtk.py [--size N | WxH] [--runs R] [--mappers raycast,zsweep,pt] [--no-lines]
                 [--scenes torus64,oxygen_post,torso,bluntfin,torus64_dense|all] [--photic PATH] [--out DIR]

Sub-commands (used by the above, or by hand):
  compare_vtk.py gen-torus N OUT.off        64^3 torus grid, the field of photic's mesh.grid
  compare_vtk.py worker ...                 one VTK mapper, one scene (prints one JSON line)
  compare_vtk.py table [results.json]       prints the tables again from a results file
  compare_vtk.py scene-helper ...           prints TF points / a look-at eye for a scene file

The mapping of photic's scene to VTK (see bench/README.md):
  camera   photic's look-at position/target/up/fov (data units, vertical fov) ->
           vtkCamera Position/FocalPoint/ViewUp/ViewAngle (vertical by default).
  colour   transfer_function.points [value, r, g, b, tau] -> vtkColorTransferFunction RGB
           points at the same values (RGB space, clamped: constant beyond the ends, as photic).
  opacity  photic: tau per unit-cube length (the data box scaled so its longest side L is 1),
           so tau / L per data unit. VTK's unstructured-grid mappers read the scalar-opacity
           value a as an attenuation a / U per data unit, U = ScalarOpacityUnitDistance
           (partial pre-integration: Colors[i].c[3] = opacity / unit_distance; projected
           tetrahedra: alpha = 1 - exp(-a * depth / unit_distance)). Equal absorption:
           a = tau * U / L. We take U = L / max(tau), so a = tau / max(tau) spans [0, 1]
           (projected tetrahedra stores a in 8 bits and cannot take a > 1). Both interpolate
           the attenuation linearly between the points, so the mapping is exact, not fitted.
"""
import argparse
import hashlib
import json
import math
import os
import re
import shutil
import statistics
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
DATASETS = os.environ.get("PHOTIC_DATASETS_DIR", os.path.join(os.path.dirname(REPO), "shared", "datasets"))
MAPPERS = ["raycast", "zsweep", "pt"]
MAPPER_NAMES = {
    "raycast": "vtkUnstructuredGridVolumeRayCastMapper",
    "zsweep": "vtkUnstructuredGridVolumeZSweepMapper",
    "pt": "vtkProjectedTetrahedraMapper",
}

# name -> scene file (in bench/), where its mesh comes from, the .vtu both renderers read, and
# the isovalue of photic's two extra variants (an isosurface, then the same with its photic
# extremum lines; VTK's volume mappers draw neither).
# DEFAULT_SCENES run unless --scenes says otherwise; "all" adds torus64_dense (tau x 10).
SCENES = {
    "torus64": {"scene": "torus64_vtk.json", "source": ("torus", 64), "vtu": "torus64.vtu", "iso": 0.0},
    "torus64_dense": {"scene": "torus64_dense_vtk.json", "source": ("torus", 64), "vtu": "torus64.vtu", "iso": 0.0},
    "oxygen_post": {"scene": "oxygen_post_vtk.json", "source": ("file", "oxygen_post/post.off"),
                    "vtu": "oxygen_post.vtu", "iso": 2.7},
    "torso": {"scene": "torso_vtk.json", "source": ("file", "torso/torso_laplace.off"), "vtu": "torso.vtu",
              "iso": 0.5},
    "bluntfin": {"scene": "bluntfin_vtk.json", "source": ("file", "bluntfin/bluntfin.off"), "vtu": "bluntfin.vtu",
                 "iso": 1.3},
}
DEFAULT_SCENES = "torus64,oxygen_post,torso,bluntfin"
# photic's variants: the scene as VTK renders it, then with a translucent isosurface, then with
# its lines too. The last two are timed only (VTK has no picture to compare them with).
VARIANTS = ["volume", "iso", "lines"]


def variant_sets(spec, variant):
    """The --set overrides of a photic variant."""
    if variant == "volume":
        return []
    iso = {"value": spec["iso"], "color": [0.95, 0.85, 0.7], "opacity": 0.6,
           "pel": {"enabled": variant == "lines"}}
    # Shaded by a headlight (the benchmark scenes have no lights: the volume needs none).
    return ["--set", "isosurfaces=" + json.dumps([iso]), "--set", 'lights=[{"type": "headlight"}]']


# ----------------------------------------------------------------------------- scene files

def strip_comments(text):
    """photic's JSON dialect: // to the end of the line, outside strings."""
    out, i, n, in_str = [], 0, len(text), False
    while i < n:
        c = text[i]
        if in_str:
            out.append(c)
            if c == "\\" and i + 1 < n:
                out.append(text[i + 1])
                i += 1
            elif c == '"':
                in_str = False
        elif c == '"':
            in_str = True
            out.append(c)
        elif c == "/" and i + 1 < n and text[i + 1] == "/":
            while i < n and text[i] != "\n":
                i += 1
            continue
        else:
            out.append(c)
        i += 1
    return "".join(out)


def load_scene(path):
    with open(path) as f:
        return json.loads(strip_comments(f.read()))


# ----------------------------------------------------------------------------- the torus grid

def gen_torus(n, out):
    """The mesh photic's mesh.grid {"points": [n, n, n], "fields": ["torus"], "split": "six"}
    builds (mesh/build/grid.cpp, mesh/build/analytic_fields.cpp): points over [-1, 1]^3, the last
    exactly on 1, vertex id i + n (j + n k); each cell six tets around the diagonal p0-p6; field
    hypot(0.6 - hypot(x, y), z) - 0.25 (the signed distance to the torus). Note that
    datasets/generate_torus_off.py writes another field, (0.6 - r)^2 + z^2 - 0.25^2."""
    lo, hi = -1.0, 1.0
    step = (hi - lo) / (n - 1)
    coord = [hi if i == n - 1 else lo + i * step for i in range(n)]
    tmp = out + ".tmp"
    with open(tmp, "w") as f:
        f.write(f"{n ** 3} {6 * (n - 1) ** 3}\n")
        lines = []
        for k in range(n):
            z = coord[k]
            for j in range(n):
                y = coord[j]
                for i in range(n):
                    x = coord[i]
                    s = math.hypot(0.6 - math.hypot(x, y), z) - 0.25
                    lines.append(f"{x!r} {y!r} {z!r} {s!r}\n")
            f.write("".join(lines))
            lines.clear()
        six = [(0, 1, 2, 6), (0, 2, 3, 6), (0, 3, 7, 6), (0, 7, 4, 6), (0, 4, 5, 6), (0, 5, 1, 6)]
        for k in range(n - 1):
            for j in range(n - 1):
                for i in range(n - 1):
                    v = i + n * (j + n * k)
                    p = (v, v + 1, v + 1 + n, v + n, v + n * n, v + 1 + n * n, v + 1 + n + n * n, v + n + n * n)
                    for t in six:
                        lines.append("%d %d %d %d\n" % (p[t[0]], p[t[1]], p[t[2]], p[t[3]]))
            f.write("".join(lines))
            lines.clear()
    os.replace(tmp, out)


# ----------------------------------------------------------------------------- helpers for scene files

def colormap_anchors(name):
    """The anchors of photic's colour map `name`, read from core/colormaps.cpp."""
    src = open(os.path.join(REPO, "core", "colormaps.cpp")).read()
    table = {"viridis": "kViridis", "magma": "kMagma", "inferno": "kInferno", "plasma": "kPlasma",
             "cividis": "kCividis", "cool-warm": "kCoolWarm", "gray": "kGray"}[name]
    body = re.search(r"constexpr Anchor " + table + r"\[\] = \{(.*?)\};", src, re.S).group(1)
    consts = {"k8": 1 / 8, "k9": 1 / 9, "k16": 1 / 16, "k32": 1 / 32}
    anchors = []
    for t, rgb in re.findall(r"\{([^{},]+),\s*0x([0-9A-Fa-f]{6})\}", body):
        t = t.strip().rstrip("f")
        m = re.match(r"(\d+) \* (k\d+)", t)
        tv = int(m.group(1)) * consts[m.group(2)] if m else float(t)
        c = int(rgb, 16)
        anchors.append((tv, ((c >> 16) & 255) / 255, ((c >> 8) & 255) / 255, (c & 255) / 255))
    return anchors


def tf_points(colormap, samples, rng, opacity):
    """photic's makeTransferFunction (render/renderer.cpp) in Python: the map sampled at
    `samples` points over rng, merged with the opacity points -> [value, r, g, b, tau]."""
    a = colormap_anchors(colormap)

    def sample(t):
        if t <= a[0][0]:
            return a[0][1:]
        if t >= a[-1][0]:
            return a[-1][1:]
        for k in range(1, len(a)):
            if t < a[k][0]:
                f = (t - a[k - 1][0]) / (a[k][0] - a[k - 1][0])
                return tuple(a[k - 1][c] + f * (a[k][c] - a[k - 1][c]) for c in (1, 2, 3))
        return a[-1][1:]

    n = samples
    colors = [sample(i / (n - 1)) for i in range(n)]
    op = sorted(opacity)

    def tau_at(v):
        if v <= op[0][0]:
            return op[0][1]
        if v >= op[-1][0]:
            return op[-1][1]
        for k in range(1, len(op)):
            if v <= op[k][0]:
                f = (v - op[k - 1][0]) / (op[k][0] - op[k - 1][0])
                return op[k - 1][1] + f * (op[k][1] - op[k - 1][1])
        return op[-1][1]

    def color_at(v):
        f = min(max((v - rng[0]) / (rng[1] - rng[0]), 0.0), 1.0) * (n - 1)
        i = min(int(f), n - 2)
        return tuple(colors[i][c] + (f - i) * (colors[i + 1][c] - colors[i][c]) for c in range(3))

    values = sorted(set([rng[0] + (rng[1] - rng[0]) * i / (n - 1) for i in range(n)] + [o[0] for o in op]))
    return [[round(v, 6)] + [round(c, 6) for c in color_at(v)] + [round(tau_at(v), 6)] for v in values]


def orbit_eye(bmin, bmax, azimuth, elevation, fov, fit_margin=1.05):
    """photic's orbit camera with up = +z and the fitted distance (docs/scene.md, Fit): the eye
    of the equivalent look-at camera, looking at the centre of the bounds."""
    c = [(a + b) / 2 for a, b in zip(bmin, bmax)]
    s = math.dist(bmin, bmax) / 2
    d = s * fit_margin / math.sin(math.radians(fov) / 2)
    az, el = math.radians(azimuth), math.radians(elevation)
    off = (math.cos(el) * math.cos(az), math.cos(el) * math.sin(az), math.sin(el))
    return [round(c[i] + d * off[i], 6) for i in range(3)], [round(x, 9) for x in c]


def scene_helper(args):
    out = {}
    if args.colormap:
        out["points"] = tf_points(args.colormap, args.samples, json.loads(args.range), json.loads(args.opacity))
    if args.bounds:
        b = json.loads(args.bounds)
        out["position"], out["target"] = orbit_eye(b[0], b[1], args.azimuth, args.elevation, args.fov)
    print(json.dumps(out))


# ----------------------------------------------------------------------------- VTK worker

def vtk_worker(args):
    import vtkmodules.vtkRenderingOpenGL2  # noqa: F401  (the OpenGL overrides)
    import vtkmodules.vtkRenderingVolumeOpenGL2  # noqa: F401
    from vtkmodules.vtkIOXML import vtkXMLUnstructuredGridReader
    from vtkmodules.vtkIOImage import vtkPNGWriter
    from vtkmodules.vtkRenderingCore import (vtkColorTransferFunction, vtkRenderer, vtkRenderWindow,
                                             vtkVolume, vtkVolumeProperty, vtkWindowToImageFilter)
    from vtkmodules.vtkCommonDataModel import vtkPiecewiseFunction
    from vtkmodules.vtkRenderingVolume import (vtkProjectedTetrahedraMapper,
                                               vtkUnstructuredGridVolumeRayCastMapper,
                                               vtkUnstructuredGridVolumeZSweepMapper)
    from vtkmodules.vtkCommonCore import vtkVersion

    scene = load_scene(args.scene)
    width, height = (int(x) for x in args.size.split("x"))
    t0 = time.perf_counter()
    reader = vtkXMLUnstructuredGridReader()
    reader.SetFileName(args.mesh)
    reader.Update()
    grid = reader.GetOutput()
    t_load = time.perf_counter() - t0
    field = scene.get("mesh", {}).get("field") or grid.GetPointData().GetArrayName(0)
    grid.GetPointData().SetActiveScalars(field)
    b = grid.GetBounds()
    longest = max(b[1] - b[0], b[3] - b[2], b[5] - b[4])

    tf = scene["transfer_function"]["points"]
    tau_max = max(p[4] for p in tf)
    unit = longest / tau_max if tau_max > 0 else longest
    ctf = vtkColorTransferFunction()
    ctf.SetColorSpaceToRGB()
    ctf.ClampingOn()
    otf = vtkPiecewiseFunction()
    otf.ClampingOn()
    for v, r, g, bl, tau in tf:
        ctf.AddRGBPoint(v, r, g, bl)
        otf.AddPoint(v, tau * unit / longest)
    prop = vtkVolumeProperty()
    prop.SetColor(ctf)
    prop.SetScalarOpacity(otf)
    prop.SetScalarOpacityUnitDistance(unit)
    prop.SetInterpolationTypeToLinear()
    prop.ShadeOff()
    prop.IndependentComponentsOn()

    if args.mapper == "raycast":
        mapper = vtkUnstructuredGridVolumeRayCastMapper()
    elif args.mapper == "zsweep":
        mapper = vtkUnstructuredGridVolumeZSweepMapper()
    else:
        mapper = vtkProjectedTetrahedraMapper()
    if args.mapper in ("raycast", "zsweep"):
        mapper.AutoAdjustSampleDistancesOff()
        mapper.SetImageSampleDistance(1.0)
    mapper.SetInputData(grid)
    mapper.SetScalarModeToUsePointFieldData()
    mapper.SelectScalarArray(field)
    volume = vtkVolume()
    volume.SetMapper(mapper)
    volume.SetProperty(prop)

    ren = vtkRenderer()
    bg = scene.get("image", {}).get("background", [1, 1, 1, 1])
    ren.SetBackground(bg[0], bg[1], bg[2])
    ren.AddVolume(volume)
    cam = ren.GetActiveCamera()
    c = scene["camera"]
    cam.SetPosition(*c["position"])
    cam.SetFocalPoint(*c["target"])
    cam.SetViewUp(*c.get("up", [0, 0, 1]))
    cam.SetViewAngle(c.get("fov", 30))
    ren.ResetCameraClippingRange()
    win = vtkRenderWindow()
    win.SetOffScreenRendering(1)
    win.SetMultiSamples(0)
    win.SetSize(width, height)
    win.AddRenderer(ren)

    def frame():
        t = time.perf_counter()
        win.Render()
        win.WaitForCompletion()
        return time.perf_counter() - t

    t_first = frame()
    times, draw = [], []
    for _ in range(args.runs):
        times.append(frame())
        draw.append(mapper.GetTimeToDraw())
    grab = vtkWindowToImageFilter()
    grab.SetInput(win)
    grab.SetInputBufferTypeToRGB()
    grab.ReadFrontBufferOff()
    grab.Update()
    png = vtkPNGWriter()
    png.SetFileName(args.png)
    png.SetInputConnection(grab.GetOutputPort())
    png.Write()
    print(json.dumps({
        "mapper": MAPPER_NAMES[args.mapper], "vtk": vtkVersion.GetVTKVersion(),
        "tets": grid.GetNumberOfCells(), "points": grid.GetNumberOfPoints(),
        "load_s": t_load, "first_frame_s": t_first, "rerender_s": times,
        "rerender_median_s": statistics.median(times) if times else None,
        "mapper_time_to_draw_s": draw, "opacity_unit_distance": unit, "longest_side": longest,
        "threads": mapper.GetNumberOfThreads() if args.mapper == "raycast" else 1,
    }))


# ----------------------------------------------------------------------------- images

def read_rgb(path):
    import numpy as np
    from PIL import Image
    return np.asarray(Image.open(path).convert("RGB"), dtype=np.float64) / 255.0


def rmse(a, b, bg):
    import numpy as np
    if a.shape != b.shape:
        return None, None
    d2 = (a - b) ** 2
    full = float(np.sqrt(d2.mean()))
    bgv = np.asarray(bg[:3], dtype=np.float64)
    fg = (np.abs(a - bgv).max(axis=2) > 1.5 / 255) | (np.abs(b - bgv).max(axis=2) > 1.5 / 255)
    fgr = float(np.sqrt(d2[fg].mean())) if fg.any() else 0.0
    return full, fgr


def side_by_side(panels, out, diff_gain=4.0):
    """Row 1: the images, labelled; row 2: |VTK - photic| * diff_gain (white = equal)."""
    import numpy as np
    from PIL import Image, ImageDraw, ImageFont
    imgs = [(label, read_rgb(p)) for label, p in panels]
    h, w = imgs[0][1].shape[:2]
    sheet = Image.new("RGB", (w * len(imgs), 2 * h), (255, 255, 255))
    try:
        font = ImageFont.truetype("/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf", max(12, h // 40))
    except OSError:
        font = ImageFont.load_default()
    draw = ImageDraw.Draw(sheet)
    ref = imgs[0][1]
    for k, (label, im) in enumerate(imgs):
        sheet.paste(Image.fromarray((im * 255 + 0.5).astype(np.uint8)), (k * w, 0))
        draw.text((k * w + 8, 6), label, fill=(0, 0, 0), font=font)
        if k > 0 and im.shape == ref.shape:
            d = np.clip(1.0 - np.abs(im - ref).max(axis=2) * diff_gain, 0, 1)
            sheet.paste(Image.fromarray((d * 255 + 0.5).astype(np.uint8)).convert("RGB"), (k * w, h))
            draw.text((k * w + 8, h + 6), f"|{label} - photic| x{diff_gain:g}", fill=(0, 0, 0), font=font)
    sheet.save(out)


# ----------------------------------------------------------------------------- the benchmark

def run(cmd, **kw):
    r = subprocess.run(cmd, capture_output=True, text=True, **kw)
    if r.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} failed ({r.returncode}):\n{r.stdout}\n{r.stderr}")
    return r


def ensure_mesh(name, spec, photic, meshdir):
    vtu = os.path.join(meshdir, spec["vtu"])
    kind, arg = spec["source"]
    if kind == "torus":
        src = os.path.join(meshdir, f"torus{arg}.off")
        if not os.path.exists(src):
            print(f"[{name}] writing {src} ({arg}^3 grid, six tets per cell)", flush=True)
            gen_torus(arg, src)
    else:
        src = os.path.join(DATASETS, arg)
        if not os.path.exists(src):
            return None
    if not os.path.exists(vtu) or os.path.getmtime(vtu) < os.path.getmtime(src):
        print(f"[{name}] photic convert {src} -> {vtu}", flush=True)
        run([photic, "convert", src, "-o", vtu, "--encoding", "appended", "-q"])
    return vtu


def photic_runs(photic, scene, vtu, size, png, runs, sets=()):
    out = []
    for _ in range(runs):
        cmd = [photic, "render", scene, "--set", f"mesh.file={vtu}", *sets, "--size", size, "-o", png, "--json"]
        t = time.perf_counter()
        r = run(cmd)
        wall = time.perf_counter() - t
        stats = json.loads(r.stdout.strip().splitlines()[-1])
        out.append({"wall_s": wall, "times": stats["times"], "threads": stats.get("threads"),
                    "rays_in_mesh": stats.get("rays_in_mesh"), "cell_steps": stats.get("cell_steps"),
                    "line_pixels": stats.get("line_pixels")})
    return out


def photic_warm(photic, scene, vtu, size, runs):
    """Frames after the first in one process (photic bench: 1 untimed frame, then runs), as
    VTK's re-renders are: the render times."""
    cmd = [photic, "bench", scene, "--set", f"mesh.file={vtu}", "--size", size, "--runs", str(runs),
           "--warmup", "1", "--json"]
    r = run(cmd)
    return json.loads(r.stdout)["variants"][0]["render"]["runs"]


def med(xs):
    return statistics.median(xs) if xs else None


def main():
    if len(sys.argv) > 1 and sys.argv[1] == "gen-torus":
        gen_torus(int(sys.argv[2]), sys.argv[3])
        return
    if len(sys.argv) > 1 and sys.argv[1] == "table":
        path = sys.argv[2] if len(sys.argv) > 2 else os.path.join(HERE, "out", "results.json")
        results = json.load(open(path))
        for e in results["scenes"]:
            summarize(e)
        print_table(results)
        return
    if len(sys.argv) > 1 and sys.argv[1] == "worker":
        p = argparse.ArgumentParser(prog="compare_vtk.py worker")
        p.add_argument("--scene", required=True)
        p.add_argument("--mesh", required=True)
        p.add_argument("--mapper", choices=MAPPERS, required=True)
        p.add_argument("--size", required=True)
        p.add_argument("--runs", type=int, default=3)
        p.add_argument("--png", required=True)
        vtk_worker(p.parse_args(sys.argv[2:]))
        return
    if len(sys.argv) > 1 and sys.argv[1] == "scene-helper":
        p = argparse.ArgumentParser(prog="compare_vtk.py scene-helper")
        p.add_argument("--colormap")
        p.add_argument("--samples", type=int, default=16)
        p.add_argument("--range", help="[lo, hi]")
        p.add_argument("--opacity", help="[[value, tau], ...]")
        p.add_argument("--bounds", help="[[xmin, ymin, zmin], [xmax, ymax, zmax]]")
        p.add_argument("--azimuth", type=float, default=30)
        p.add_argument("--elevation", type=float, default=25)
        p.add_argument("--fov", type=float, default=30)
        scene_helper(p.parse_args(sys.argv[2:]))
        return

    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--size", default="1024", help="N or WxH (default 1024)")
    p.add_argument("--runs", type=int, default=3, help="timed frames per renderer (median; default 3)")
    p.add_argument("--mappers", default="raycast,zsweep,pt", help="subset of raycast,zsweep,pt")
    p.add_argument("--scenes", default=DEFAULT_SCENES,
                   help=f"comma-separated subset of {', '.join(SCENES)}, or all (default {DEFAULT_SCENES})")
    p.add_argument("--photic", default=os.path.join(REPO, "build", "cli", "photic"))
    p.add_argument("--out", default=os.path.join(HERE, "out"))
    p.add_argument("--timeout", type=float, default=1800, help="seconds per VTK mapper run")
    p.add_argument("--no-lines", action="store_true",
                   help="only the volume: skip photic's isosurface and photic-extremum-line variants")
    a = p.parse_args()
    variants = VARIANTS[:1] if a.no_lines else VARIANTS
    size = a.size if "x" in a.size else f"{a.size}x{a.size}"
    mappers = [m.strip() for m in a.mappers.split(",") if m.strip()]
    for m in mappers:
        if m not in MAPPERS:
            p.error(f"unknown mapper '{m}' (known: {', '.join(MAPPERS)})")
    scenes = list(SCENES) if a.scenes == "all" else [s.strip() for s in a.scenes.split(",") if s.strip()]
    for s in scenes:
        if s not in SCENES:
            p.error(f"unknown scene '{s}' (known: {', '.join(SCENES)})")
    meshdir = os.path.join(a.out, "meshes")
    os.makedirs(meshdir, exist_ok=True)
    # A private copy of the binary: others may rebuild build/cli/photic during a long run.
    source_binary = os.path.abspath(a.photic)
    photic = os.path.join(a.out, "photic.snapshot")
    shutil.copy2(source_binary, photic + ".tmp")
    os.replace(photic + ".tmp", photic)
    version = run([photic, "--version"]).stdout.strip()
    try:
        commit = run(["git", "-C", REPO, "describe", "--always", "--dirty"]).stdout.strip()
    except (RuntimeError, OSError):
        commit = None
    with open(photic, "rb") as f:
        digest = hashlib.sha256(f.read()).hexdigest()[:16]
    mtime = time.strftime("%Y-%m-%dT%H:%M:%S", time.localtime(os.path.getmtime(source_binary)))
    results = {"photic": version, "photic_binary": source_binary, "photic_binary_mtime": mtime,
               "photic_binary_sha256": digest, "repo_commit": commit, "size": size,
               "runs": a.runs, "nproc": os.cpu_count(),
               "started": time.strftime("%Y-%m-%dT%H:%M:%S"), "scenes": []}

    for name in scenes:
        spec = SCENES[name]
        scene_path = os.path.join(HERE, spec["scene"])
        vtu = ensure_mesh(name, spec, photic, meshdir)
        if vtu is None:
            print(f"[{name}] skipped: {spec['source'][1]} not found under {DATASETS}", flush=True)
            continue
        scene = load_scene(scene_path)
        bg = scene.get("image", {}).get("background", [1, 1, 1, 1])
        ppng = os.path.join(a.out, f"{name}_photic.png")
        load0 = os.getloadavg()[0]
        extra = {}

        def photic_variants(when):
            for v in variants:
                print(f"[{name}] photic {v} x{a.runs}{when}", flush=True)
                png = ppng if v == "volume" else os.path.join(a.out, f"{name}_photic_{v}.png")
                yield v, photic_runs(photic, scene_path, vtu, size, png, a.runs, variant_sets(spec, v))

        for v, runs in photic_variants(""):
            extra[v] = {"runs": runs}
        pr = extra.pop("volume")["runs"]
        print(f"[{name}] photic bench (1 + {a.runs} frames in one process)", flush=True)
        warm = photic_warm(photic, scene_path, vtu, size, a.runs)
        entry = {"scene": name, "scene_file": os.path.relpath(scene_path, REPO), "mesh": vtu, "size": size,
                 "loadavg_1min": [load0], "photic": {"runs": pr, "warm_s": warm}, "photic_variants": extra, "vtk": {}}
        for m in mappers:
            vpng = os.path.join(a.out, f"{name}_{m}.png")
            print(f"[{name}] VTK {MAPPER_NAMES[m]} (1 + {a.runs} frames)", flush=True)
            cmd = [sys.executable, os.path.abspath(__file__), "worker", "--scene", scene_path, "--mesh", vtu,
                   "--mapper", m, "--size", size, "--runs", str(a.runs), "--png", vpng]
            try:
                r = run(cmd, timeout=a.timeout)
                res = json.loads(r.stdout.strip().splitlines()[-1])
                res["stderr"] = r.stderr.strip()[-2000:]
                res["rmse"], res["rmse_foreground"] = rmse(read_rgb(vpng), read_rgb(ppng), bg)
            except (RuntimeError, subprocess.TimeoutExpired, ValueError, IndexError) as e:
                res = {"mapper": MAPPER_NAMES[m], "error": str(e)[-2000:]}
                print(f"[{name}] {m} failed: {str(e)[-500:]}", flush=True)
            entry["vtk"][m] = res
            entry["loadavg_1min"].append(os.getloadavg()[0])
            entry["tets"] = entry.get("tets") or res.get("tets")
        # photic once more after VTK, so that its median brackets the VTK runs in time.
        for v, runs in photic_variants(" (after VTK)"):
            (entry["photic"] if v == "volume" else extra[v])["runs_after_vtk"] = runs
        print(f"[{name}] photic bench (after VTK)", flush=True)
        entry["photic"]["warm_s"] += photic_warm(photic, scene_path, vtu, size, a.runs)
        entry["loadavg_1min"].append(os.getloadavg()[0])
        if entry.get("tets") is None:
            info = json.loads(run([photic, "info", vtu, "--json"]).stdout)
            entry["tets"] = info["tets"]
        summarize(entry)
        panels = [("photic", ppng)] + [(m, os.path.join(a.out, f"{name}_{m}.png"))
                                       for m in mappers if "error" not in entry["vtk"][m]]
        sbs = os.path.join(a.out, f"{name}_side_by_side.png")
        side_by_side(panels, sbs)
        entry["side_by_side"] = sbs
        results["scenes"].append(entry)
        with open(os.path.join(a.out, "results.json"), "w") as f:
            json.dump(results, f, indent=2)

    print_table(results, mappers)
    print(f"\nresults: {os.path.join(a.out, 'results.json')}; images: {a.out}/<scene>_*.png")


def summarize(entry):
    """Medians (and minima) of photic's 2R processes and of each mapper's R re-renders; ratios."""
    before, after = entry["photic"]["runs"], entry["photic"].get("runs_after_vtk", [])
    allp = before + after
    render = [r["times"]["render"] for r in allp]
    entry["photic"].update({
        "render_s": med(render), "render_min_s": min(render),
        "render_before_vtk_s": med([r["times"]["render"] for r in before]),
        "render_after_vtk_s": med([r["times"]["render"] for r in after]),
        "load_s": med([r["times"]["load"] for r in allp]),
        "prepare_s": med([sum(r["times"].get(k, 0) for k in ("gradients", "embree", "table", "region")) for r in allp]),
        "total_s": med([r["times"]["total"] for r in allp]),
        "wall_s": med([r["wall_s"] for r in allp]), "threads": allp[0]["threads"]})
    ph = entry["photic"]
    ph["warm_median_s"] = med(ph.get("warm_s", []))  # results of older runs have none
    for v in entry.get("photic_variants", {}).values():
        runs = v["runs"] + v.get("runs_after_vtk", [])
        v["render_s"] = med([r["times"]["render"] for r in runs])
        v["render_min_s"] = min(r["times"]["render"] for r in runs)
        v["line_pixels"] = runs[0].get("line_pixels")
    for res in entry["vtk"].values():
        if res.get("rerender_s"):
            res["rerender_median_s"] = med(res["rerender_s"])
            res["rerender_min_s"] = min(res["rerender_s"])
            res["ratio_vs_photic_render"] = res["rerender_median_s"] / ph["render_s"]
            res["ratio_vs_photic_wall"] = res["rerender_median_s"] / ph["wall_s"]
            res["ratio_min_vs_photic_min"] = res["rerender_min_s"] / ph["render_min_s"]
            if ph["warm_median_s"]:
                res["ratio_vs_photic_warm"] = res["rerender_median_s"] / ph["warm_median_s"]


def format_rows(rows):
    widths = [max(len(r[i]) for r in rows) for i in range(len(rows[0]))]
    out = []
    for k, r in enumerate(rows):
        out.append("| " + " | ".join(c.ljust(w) for c, w in zip(r, widths)) + " |")
        if k == 0:
            out.append("|" + "|".join("-" * (w + 2) for w in widths) + "|")
    return "\n".join(out)


def print_table(results, mappers=None):
    if mappers is None:
        mappers = [m for m in MAPPERS if any(m in e["vtk"] for e in results["scenes"])]
    vtkv = next((r["vtk"] for e in results["scenes"] for r in e["vtk"].values() if "vtk" in r), "?")
    runs = results["runs"]
    print(f"\n{results['photic']} vs VTK {vtkv}, {results['size']}, {results['nproc']} cores. Medians: VTK of "
          f"{runs} re-renders (after one untimed frame), photic of {2 * runs} processes ({runs} before the VTK "
          f"runs, {runs} after; their medians in brackets). Ratio = VTK / photic render; RMSE vs photic on "
          f"RGB in [0, 1], whole image (foreground only). Load avg: the 1-minute load average seen "
          f"during the scene (the cores are shared).")
    head = ["scene", "tets", "size", "load avg", "photic render (before/after)", "photic load", "photic wall"]
    for m in mappers:
        head += [f"{m}", f"{m}/photic", f"{m} RMSE (fg)"]
    rows, best = [head], [["scene", "photic render"] + [f"{m} (ratio)" for m in mappers]]
    for e in results["scenes"]:
        ph = e["photic"]
        la = e.get("loadavg_1min") or []
        row = [e["scene"], f"{e['tets'] / 1e6:.2f} M", e["size"],
               f"{min(la):.1f}-{max(la):.1f}" if la else "?", f"{ph['render_s']:.2f} s ({ph['render_before_vtk_s']:.2f}/{ph['render_after_vtk_s']:.2f})",
               f"{ph['load_s']:.2f} s", f"{ph['wall_s']:.2f} s"]
        brow = [e["scene"], f"{ph['render_min_s']:.2f} s"]
        for m in mappers:
            r = e["vtk"].get(m, {})
            if r.get("rerender_median_s"):
                row += [f"{r['rerender_median_s']:.2f} s", f"{r['ratio_vs_photic_render']:.2f}x",
                        f"{r['rmse']:.4f} ({r['rmse_foreground']:.4f})"]
                brow += [f"{r['rerender_min_s']:.2f} s ({r['ratio_min_vs_photic_min']:.2f}x)"]
            else:
                row += ["failed" if m in e["vtk"] else "-", "-", "-"]
                brow += ["-"]
        rows.append(row)
        best.append(brow)
    print(format_rows(rows))
    print("\nBest of the runs (minimum re-render time; ratio of minima), less sensitive to other load:")
    print(format_rows(best))
    warm = [e for e in results["scenes"] if e["photic"].get("warm_median_s")]
    if warm:
        print("\nLike for like: photic's frames after the first in one process (photic bench, 2 x runs frames, "
              "before and after VTK), as VTK's re-renders are; the table above takes the one frame of each "
              "photic process, its first.")
        rows = [["scene", "photic first frame", "photic re-render"] + [f"{m}/photic re-render" for m in mappers]]
        for e in warm:
            ph = e["photic"]
            row = [e["scene"], f"{ph['render_s']:.3f} s", f"{ph['warm_median_s']:.3f} s"]
            for m in mappers:
                r = e["vtk"].get(m, {})
                row.append(f"{r['ratio_vs_photic_warm']:.2f}x" if r.get("ratio_vs_photic_warm") else "-")
            rows.append(row)
        print(format_rows(rows))
    with_lines = [e for e in results["scenes"] if "lines" in e.get("photic_variants", {})]
    if not with_lines:
        return
    print("\nphotic with an isosurface (opacity 0.6) and with its photic extremum lines, medians of the same "
          "number of processes; VTK's volume mappers draw neither, so the ratios set VTK's volume-only re-render "
          "against photic doing more. Lines cost = lines / iso.")
    head = ["scene", "photic volume", "photic iso", "photic iso + lines", "lines cost", "line pixels"]
    head += [f"{m}/photic lines" for m in mappers]
    rows = [head]
    for e in with_lines:
        ph, pv = e["photic"], e["photic_variants"]
        iso, lines = pv["iso"]["render_s"], pv["lines"]["render_s"]
        row = [e["scene"], f"{ph['render_s']:.2f} s", f"{iso:.2f} s", f"{lines:.2f} s", f"{lines / iso:.3f}",
               str(pv["lines"].get("line_pixels"))]
        for m in mappers:
            r = e["vtk"].get(m, {})
            row.append(f"{r['rerender_median_s'] / lines:.2f}x" if r.get("rerender_median_s") else "-")
        rows.append(row)
    print(format_rows(rows))


if __name__ == "__main__":
    main()
