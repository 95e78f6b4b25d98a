#!/usr/bin/python3
"""VTK 9.1 against volscene on the same worlds: frame rates and PSNR against `reference`.

For each bench world (worlds/bench/{blobs,marschner-lobb,hybrid}.wrl, volumes generated at
256³ uint8 by `volscene generate`), builds the same scene in VTK: the same NRRD volume, box,
camera, classification, sample distance (1 voxel), background and lighting, and for hybrid
the translucent sphere and opaque box with depth peeling for volumes. Times each VTK volume
mapper and volscene's raycast, cpuraycast and shearwarp over the same orbit, interleaved in one run so
that the other engineers' load on the shared cores falls on both alike, and measures each
one's frame at the world's viewpoint against `volscene render --method reference`.

`--check` first renders small analytic cases (a constant volume, a ramp, a translucent
sphere in a constant volume) with both and compares them to the closed-form image, which
is how the conventions in make_mapper and load_volume were matched.

VTK is not a volscene dependency. Install it for this script only (Debian 12):
    apt-get install -y --no-install-recommends python3-vtk9 python3-numpy xvfb xauth
and run it with Debian's python (/usr/bin/python3). Without a DISPLAY the script re-runs
itself under `xvfb-run -a` (VTK's Debian build renders through GLX; on this machine that is
Mesa's llvmpipe, the same rasteriser volscene's OSMesa uses).

usage: scripts/vtk_compare.py [--out DIR] [--frames N] [--repeat R] [--size WxH]
                              [--worlds a,b] [--mappers gpu,fixed,smart]
                              [--check [--check-dims N]] [--no-bench]
"""

import argparse
import math
import os
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

try:
    import types

    import numpy as np
    # The modules one by one: `import vtk` also loads vtkIOMPIImage, whose vtkPNrrdReader
    # replaces vtkNrrdReader and fails without an MPI controller.
    from vtkmodules import (vtkCommonCore, vtkCommonDataModel, vtkCommonMath,
                            vtkCommonTransforms, vtkFiltersGeneral, vtkFiltersSources,
                            vtkIOImage, vtkRenderingCore, vtkRenderingVolume)
    import vtkmodules.vtkRenderingOpenGL2  # noqa: F401 (the GL render window and mappers)
    from vtkmodules import vtkRenderingVolumeOpenGL2
    from vtkmodules.util import numpy_support

    vtk = types.SimpleNamespace()
    for module in (vtkCommonCore, vtkCommonDataModel, vtkCommonMath, vtkCommonTransforms,
                   vtkFiltersGeneral, vtkFiltersSources, vtkIOImage, vtkRenderingCore,
                   vtkRenderingVolume, vtkRenderingVolumeOpenGL2):
        for name in dir(module):
            if name.startswith("vtk"):
                setattr(vtk, name, getattr(module, name))
except ImportError as error:
    sys.exit(
        f"vtk_compare.py: {error}. VTK is not a volscene dependency; install it for this "
        "measurement with\n  apt-get install -y --no-install-recommends python3-vtk9 "
        "python3-numpy xvfb xauth\nand run this script with /usr/bin/python3."
    )

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BENCH_WORLDS = ["blobs", "marschner-lobb", "hybrid"]
VOLUME_KINDS = ["blobs", "marschner-lobb", "shepp-logan"]


# --- A reader for the VRML97 subset the bench and check worlds use -----------------------

TOKEN = re.compile(r'"(?:[^"\\]|\\.)*"|[\[\]{}]|[^\s\[\]{},"]+')


def tokens(text):
    text = "\n".join(line.split("#", 1)[0] if not line.startswith("#VRML") else ""
                     for line in text.splitlines())
    return TOKEN.findall(text)


def is_scalar(tok):
    return tok.startswith('"') or tok in ("TRUE", "FALSE") or re.match(r"^[-+.\d]", tok)


def scalar(tok):
    if tok.startswith('"'):
        return tok[1:-1]
    if tok in ("TRUE", "FALSE"):
        return tok == "TRUE"
    return float(tok)


class Node:
    """A parsed node: its type and fields (lists of scalars, a Node, or a list of Nodes)."""

    def __init__(self, kind):
        self.kind = kind
        self.fields = {}

    def get(self, name, default=None):
        return self.fields.get(name, default)


def parse_node(toks, at, defs):
    name = None
    if toks[at] == "DEF":
        name, at = toks[at + 1], at + 2
    if toks[at] == "USE":
        return defs[toks[at + 1]], at + 2
    node = Node(toks[at])
    if toks[at + 1] != "{":
        raise ValueError(f"expected {{ after {toks[at]}")
    at += 2
    while toks[at] != "}":
        field, at = toks[at], at + 1
        if toks[at] == "[":
            at += 1
            items = []
            while toks[at] != "]":
                if is_scalar(toks[at]):
                    items.append(scalar(toks[at]))
                    at += 1
                else:
                    child, at = parse_node(toks, at, defs)
                    items.append(child)
            node.fields[field], at = items, at + 1
        elif is_scalar(toks[at]):
            values = []
            while is_scalar(toks[at]):
                values.append(scalar(toks[at]))
                at += 1
            node.fields[field] = values
        else:
            node.fields[field], at = parse_node(toks, at, defs)
    if name:
        defs[name] = node
    return node, at + 1


def parse_world(path):
    with open(path, encoding="utf-8") as f:
        toks = tokens(f.read())
    nodes, at, defs = [], 0, {}
    while at < len(toks):
        node, at = parse_node(toks, at, defs)
        nodes.append(node)
    return nodes


def axis_angle_matrix(rotation):
    x, y, z, angle = rotation
    n = math.sqrt(x * x + y * y + z * z) or 1.0
    x, y, z = x / n, y / n, z / n
    c, s, t = math.cos(angle), math.sin(angle), 1 - math.cos(angle)
    return np.array([[t * x * x + c, t * x * y - s * z, t * x * z + s * y],
                     [t * x * y + s * z, t * y * y + c, t * y * z - s * x],
                     [t * x * z - s * y, t * y * z + s * x, t * z * z + c]])


class Scene:
    """What a world says about the things VTK must reproduce, in world units."""

    def __init__(self, path):
        self.path = path
        self.headlight = True
        self.background = (0.0, 0.0, 0.0)
        self.position = np.array([0.0, 0.0, 10.0])
        self.rotation = np.eye(3)
        self.field_of_view = 0.785398
        self.volume = None  # dict: file, size, value_range, tf, lit
        self.surfaces = []  # dicts: kind, size/radius, matrix, diffuse, transparency
        viewpoint_seen = False
        for node in parse_world(path):
            if node.kind == "NavigationInfo":
                self.headlight = node.get("headlight", [True])[0]
            elif node.kind == "Background":
                sky = node.get("skyColor", [0, 0, 0])
                self.background = tuple(sky[:3])
            elif node.kind == "Viewpoint" and not viewpoint_seen:
                viewpoint_seen = True  # the first Viewpoint is bound
                self.position = np.array(node.get("position", [0, 0, 10]))
                self.rotation = axis_angle_matrix(node.get("orientation", [0, 0, 1, 0]))
                self.field_of_view = node.get("fieldOfView", [0.785398])[0]
            else:
                self.walk(node, np.eye(4))

    def walk(self, node, matrix):
        if node.kind == "Transform":
            local = np.eye(4)
            local[:3, :3] = axis_angle_matrix(node.get("rotation", [0, 0, 1, 0]))
            local[:3, :3] = local[:3, :3] * np.array(node.get("scale", [1, 1, 1]))
            local[:3, 3] = node.get("translation", [0, 0, 0])
            matrix = matrix @ local
            children = node.get("children", [])
            for child in children if isinstance(children, list) else [children]:
                self.walk(child, matrix)
        elif node.kind == "Group":
            for child in node.get("children", []):
                self.walk(child, matrix)
        elif node.kind == "Shape":
            self.shape(node, matrix)
        else:
            raise ValueError(f"{self.path}: vtk_compare.py does not map a {node.kind} node")

    def shape(self, node, matrix):
        appearance = node.get("appearance")
        material = appearance.get("material") if appearance else None
        texture = appearance.get("texture") if appearance else None
        geometry = node.get("geometry")
        if geometry.kind == "Volume":
            if not np.allclose(matrix, np.eye(4)):
                raise ValueError(f"{self.path}: a transformed Volume is not mapped")
            url = geometry.get("url")[0]
            tf = {"key": [0, 1], "color": [0, 0, 0, 1, 1, 1], "opacity": [0, 1],
                  "unitDistance": 0.0}
            if texture is not None:
                if texture.kind != "TransferFunction":
                    raise ValueError(f"{self.path}: only a TransferFunction classifies here")
                for field in tf:
                    if field in texture.fields:
                        tf[field] = texture.get(field)
                tf["unitDistance"] = float(np.ravel(tf["unitDistance"])[0])
            self.volume = {
                "file": os.path.join(os.path.dirname(self.path), url),
                "size": geometry.get("size", [0, 0, 0]),
                "value_range": geometry.get("valueRange", [0, 0]),
                "tf": tf,
                "material": material.fields if material else None,
            }
            return
        if geometry.kind not in ("Sphere", "Box"):
            raise ValueError(f"{self.path}: vtk_compare.py does not map {geometry.kind}")
        fields = material.fields if material else {}
        self.surfaces.append({
            "kind": geometry.kind,
            "radius": geometry.get("radius", [1.0])[0],
            "size": geometry.get("size", [2, 2, 2]),
            "matrix": matrix,
            "lit": material is not None,
            "diffuse": fields.get("diffuseColor", [0.8, 0.8, 0.8]),
            "transparency": fields.get("transparency", [0.0])[0],
            "ambient": fields.get("ambientIntensity", [0.2])[0],
        })

    def translucent(self):
        return any(s["transparency"] > 0 for s in self.surfaces)


# --- The VTK scene -------------------------------------------------------------------------

def load_volume(scene):
    """Reads the NRRD with vtkNrrdReader and places it as volscene does (SPEC §4).

    volscene's box spans dims × spacing centred at the origin, voxel centres half a voxel
    in from its faces, and samples between the outer centres and the faces take the edge
    voxel's value. VTK's volume ends at the outer voxel centres, so the data is padded by
    one edge-replicated voxel on each side and cropped back to volscene's box."""
    reader = vtk.vtkNrrdReader()
    reader.SetFileName(scene.volume["file"])
    reader.Update()
    image = reader.GetOutput()
    dims = np.array(image.GetDimensions())
    spacing = np.array(image.GetSpacing())
    size = np.array(scene.volume["size"], dtype=float)
    if np.all(size > 0):
        spacing = size / dims
    scalars = numpy_support.vtk_to_numpy(image.GetPointData().GetScalars())
    voxels = scalars.reshape(dims[2], dims[1], dims[0])
    lo, hi = scene.volume["value_range"]
    if lo == 0 and hi == 0:
        lo, hi = float(voxels.min()), float(voxels.max())
    padded = np.ascontiguousarray(np.pad(voxels, 1, mode="edge"))
    out = vtk.vtkImageData()
    out.SetDimensions(*(dims + 2))
    out.SetSpacing(*spacing)
    corner = -0.5 * dims * spacing
    out.SetOrigin(*(corner - 0.5 * spacing))
    array = numpy_support.numpy_to_vtk(padded.ravel(), deep=True,
                                       array_type=image.GetPointData().GetScalars().GetDataType())
    out.GetPointData().SetScalars(array)
    box = np.ravel(np.column_stack([corner, -corner]))
    return out, box, spacing, (lo, hi)


def volume_property(scene, spacing, value_range):
    tf = scene.volume["tf"]
    lo, hi = value_range
    colors = vtk.vtkColorTransferFunction()
    colors.SetColorSpaceToRGB()
    opacities = vtk.vtkPiecewiseFunction()
    for i, key in enumerate(tf["key"]):
        x = lo + key * (hi - lo)
        colors.AddRGBPoint(x, *tf["color"][3 * i:3 * i + 3])
        opacities.AddPoint(x, tf["opacity"][i])
    prop = vtk.vtkVolumeProperty()
    prop.SetColor(colors)
    prop.SetScalarOpacity(opacities)
    # SPEC §2: opacity α is reached over unitDistance u (0: the smallest voxel spacing),
    # i.e. σ = -ln(1-α)/u; VTK's correction α' = 1-(1-α)^(step/u) is the same law.
    unit = tf["unitDistance"] or float(spacing.min())
    prop.SetScalarOpacityUnitDistance(unit)
    prop.SetInterpolationTypeToLinear()
    material = scene.volume["material"]
    if material is None:
        prop.ShadeOff()
    else:
        # Blinn-Phong with the classified colour as diffuse, as SPEC §2; volscene's headlight
        # has no ambient term, VTK's light kit would add one.
        prop.ShadeOn()
        prop.SetAmbient(0.0)
        prop.SetDiffuse(1.0)
        specular = material.get("specularColor", [0, 0, 0])
        prop.SetSpecular(float(np.mean(specular)))
        prop.SetSpecularPower(128.0 * material.get("shininess", [0.2])[0])
    return prop


def make_mapper(name, data, box, spacing, step):
    """The mapper called name (gpu, fixed, smart) sampling every step world units.

    The smart mapper cannot be held to the step: VTK 9.1 locks its GPU mapper's sample
    distance to the input spacing (half a voxel here, where its frame equals the GPU
    mapper's at step 0.5 exactly) and offers no switch for it."""
    if name == "gpu":
        mapper = vtk.vtkGPUVolumeRayCastMapper()
        mapper.SetLockSampleDistanceToInputSpacing(0)
        mapper.SetUseJittering(0)
    elif name == "fixed":
        mapper = vtk.vtkFixedPointVolumeRayCastMapper()
        mapper.SetImageSampleDistance(1.0)
        mapper.SetMinimumImageSampleDistance(1.0)
        mapper.SetMaximumImageSampleDistance(1.0)
        mapper.SetInteractiveSampleDistance(step)
    elif name == "smart":
        mapper = vtk.vtkSmartVolumeMapper()
        mapper.SetRequestedRenderModeToDefault()
        mapper.SetInteractiveAdjustSampleDistances(0)
    else:
        raise ValueError(f"unknown mapper {name}")
    mapper.SetInputData(data)
    mapper.SetBlendModeToComposite()
    mapper.SetAutoAdjustSampleDistances(0)
    mapper.SetSampleDistance(step)
    if name != "fixed":
        # VTK 9.1's GPU mapper crops half a voxel outside the planes it is given (the
        # convention check finds the analytic image with the planes moved in by exactly
        # half a voxel, at 32³ and at 128³); the fixed-point mapper crops where told.
        box = box + np.ravel(np.column_stack([spacing, -spacing])) * 0.5
    mapper.SetCropping(1)
    mapper.SetCroppingRegionPlanes(*box)
    mapper.SetCroppingRegionFlagsToSubVolume()
    return mapper


def surface_actor(surface):
    if surface["kind"] == "Sphere":
        # volscene's sphere: 48 sectors, 24 stacks, poles on y; VTK's poles are on z.
        source = vtk.vtkSphereSource()
        source.SetRadius(surface["radius"])
        source.SetThetaResolution(48)
        source.SetPhiResolution(25)
        pole = vtk.vtkTransform()
        pole.RotateX(-90)
        polys = vtk.vtkTransformPolyDataFilter()
        polys.SetTransform(pole)
        polys.SetInputConnection(source.GetOutputPort())
    else:
        polys = vtk.vtkCubeSource()
        polys.SetXLength(surface["size"][0])
        polys.SetYLength(surface["size"][1])
        polys.SetZLength(surface["size"][2])
    mapper = vtk.vtkPolyDataMapper()
    mapper.SetInputConnection(polys.GetOutputPort())
    actor = vtk.vtkActor()
    actor.SetMapper(mapper)
    matrix = vtk.vtkMatrix4x4()
    for r in range(4):
        for c in range(4):
            matrix.SetElement(r, c, float(surface["matrix"][r, c]))
    actor.SetUserMatrix(matrix)
    prop = actor.GetProperty()
    prop.SetColor(*surface["diffuse"])
    prop.SetOpacity(1.0 - surface["transparency"])
    prop.SetInterpolationToPhong()
    # VRML97 lighting under the headlight: its ambientIntensity is 0, so no ambient term;
    # the default Material has no specular colour. Sphere and Box are solid.
    prop.SetAmbient(0.0)
    prop.SetDiffuse(1.0)
    prop.SetSpecular(0.0)
    prop.BackfaceCullingOn()
    if not surface["lit"]:
        prop.LightingOff()
    return actor


def bounds_centre(scene, box):
    points = [np.array([box[0], box[2], box[4]]), np.array([box[1], box[3], box[5]])]
    for s in scene.surfaces:
        half = (np.full(3, s["radius"]) if s["kind"] == "Sphere" else 0.5 * np.array(s["size"]))
        for corner in range(8):
            local = np.array([half[i] * (1 if corner >> i & 1 else -1) for i in range(3)])
            points.append((s["matrix"] @ np.append(local, 1.0))[:3])
    points = np.array(points)
    return 0.5 * (points.min(axis=0) + points.max(axis=0))


def orbit_camera(scene, centre, degrees):
    """volscene's `--orbit`: the camera turned about the vertical through the world's
    bounding-box centre."""
    turn = axis_angle_matrix([0, 1, 0, math.radians(degrees)])
    position = centre + turn @ (scene.position - centre)
    rotation = turn @ scene.rotation
    return position, rotation @ np.array([0, 0, -1.0]), rotation @ np.array([0, 1.0, 0])


class VtkView:
    """One render window with one mapper's view of a scene."""

    def __init__(self, scene, mapper_name, width, height, step_voxels):
        self.scene, self.width, self.height = scene, width, height
        data, box, spacing, value_range = load_volume(scene)
        self.centre = bounds_centre(scene, box)
        step = step_voxels * float(spacing.min())
        self.mapper = make_mapper(mapper_name, data, box, spacing, step)
        volume = vtk.vtkVolume()
        volume.SetMapper(self.mapper)
        volume.SetProperty(volume_property(scene, spacing, value_range))
        self.renderer = vtk.vtkRenderer()
        self.renderer.SetBackground(*scene.background)
        self.renderer.AddVolume(volume)
        for surface in scene.surfaces:
            self.renderer.AddActor(surface_actor(surface))
        self.renderer.AutomaticLightCreationOff()
        if scene.headlight:
            light = vtk.vtkLight()
            light.SetLightTypeToHeadlight()
            light.SetIntensity(1.0)
            self.renderer.AddLight(light)
        self.window = vtk.vtkRenderWindow()
        self.window.SetOffScreenRendering(1)
        self.window.SetMultiSamples(0)
        self.window.SetSize(width, height)
        self.window.AddRenderer(self.renderer)
        if scene.translucent():
            self.window.SetAlphaBitPlanes(1)
            self.renderer.SetUseDepthPeeling(1)
            # The fixed-point mapper composites its CPU image once, against opaque depth
            # only; with volume peeling on, VTK 9.1 draws its frame white.
            self.renderer.SetUseDepthPeelingForVolumes(0 if mapper_name == "fixed" else 1)
            self.renderer.SetMaximumNumberOfPeels(16)
            self.renderer.SetOcclusionRatio(0.0)
        camera = self.renderer.GetActiveCamera()
        # VRML97: fieldOfView spans the smaller image side; VTK's ViewAngle is vertical
        # unless told otherwise.
        camera.SetUseHorizontalViewAngle(1 if width < height else 0)
        camera.SetViewAngle(math.degrees(scene.field_of_view))
        self.grab = vtk.vtkWindowToImageFilter()
        self.grab.SetInput(self.window)
        self.grab.SetInputBufferTypeToRGB()
        self.grab.ReadFrontBufferOff()
        self.grab.ShouldRerenderOff()

    def render(self, orbit_degrees):
        position, forward, up = orbit_camera(self.scene, self.centre, orbit_degrees)
        camera = self.renderer.GetActiveCamera()
        camera.SetPosition(*position)
        distance = max(float(np.dot(self.centre - position, forward)), 1e-3)
        camera.SetFocalPoint(*(position + distance * forward))
        camera.SetViewUp(*up)
        self.renderer.ResetCameraClippingRange()
        self.window.Render()
        self.grab.Modified()
        self.grab.Update()
        return self.grab.GetOutput()

    def mode(self):
        if isinstance(self.mapper, vtk.vtkSmartVolumeMapper):
            modes = {0: "default", 1: "ray cast (CPU)", 2: "GPU", 3: "undefined", 4: "OSPRay"}
            return "smart → " + modes.get(self.mapper.GetLastUsedRenderMode(), "?")
        return self.mapper.GetClassName()


def write_png(image, path):
    writer = vtk.vtkPNGWriter()
    writer.SetFileName(path)
    writer.SetInputData(image)
    writer.Write()


def time_vtk(scene_path, mapper, width, height, frames, orbit, png):
    """First frame (reading the volume, building the pipeline, first render) and the median
    of frames 2..N of the orbit, as `volscene render --frames N --orbit DEG` counts them;
    then the frame at the world's viewpoint written to png."""
    start = time.perf_counter()
    view = VtkView(Scene(scene_path), mapper, width, height, 1.0)
    view.render(0.0)
    first = (time.perf_counter() - start) * 1000
    rest = []
    for frame in range(1, frames):
        t = time.perf_counter()
        view.render(orbit * frame)
        rest.append((time.perf_counter() - t) * 1000)
    write_png(view.render(0.0), png)
    mode = view.mode()
    view.window.Finalize()
    return first, statistics.median(rest) if rest else first, mode


# --- volscene -----------------------------------------------------------------------------

def volscene_render(volscene, world, png, width, height, method, frames=1, orbit=0.0):
    command = [volscene, "render", world, "-o", png, "--size", f"{width}x{height}",
               "--method", method]
    if frames > 1:
        command += ["--frames", str(frames), "--orbit", str(orbit)]
    done = subprocess.run(command, capture_output=True, text=True, check=False)
    if done.returncode != 0:
        raise RuntimeError(f"{' '.join(command)}: {done.stderr.strip()}")
    match = re.search(r"frames \d+ first_ms ([\d.]+) median_ms ([\d.]+)", done.stdout)
    return (float(match.group(1)), float(match.group(2))) if match else None


def read_rgb(path):
    reader = vtk.vtkPNGReader()
    reader.SetFileName(path)
    reader.Update()
    image = reader.GetOutput()
    w, h, _ = image.GetDimensions()
    pixels = numpy_support.vtk_to_numpy(image.GetPointData().GetScalars())
    pixels = pixels.reshape(h, w, -1)[::-1, :, :3]  # VTK's rows run bottom-up
    return pixels.astype(np.float64) / 255.0


def psnr(a, b):
    rmse = math.sqrt(float(np.mean((a - b) ** 2)))
    return math.inf if rmse == 0 else 20 * math.log10(1 / rmse)


def write_mosaic(paths, path):
    """The frames side by side at half size, for the docs (the full frames stay beside)."""
    tiles = []
    for frame in paths:
        rgb = read_rgb(frame)
        h, w = rgb.shape[0] // 2 * 2, rgb.shape[1] // 2 * 2
        tiles.append(rgb[:h, :w].reshape(h // 2, 2, w // 2, 2, 3).mean(axis=(1, 3)))
    mosaic = np.concatenate(tiles, axis=1)
    pixels = np.ascontiguousarray((mosaic[::-1] * 255 + 0.5).astype(np.uint8))
    image = vtk.vtkImageData()
    image.SetDimensions(mosaic.shape[1], mosaic.shape[0], 1)
    image.GetPointData().SetScalars(numpy_support.numpy_to_vtk(pixels.reshape(-1, 3), deep=True))
    write_png(image, path)


def load_average():
    with open("/proc/loadavg", encoding="ascii") as f:
        return " ".join(f.read().split()[:3])


# --- The convention check -----------------------------------------------------------------

def write_nrrd(path, voxels):
    """voxels[z, y, x] uint8, spacing 2/max(dims) (the box [-1, 1] along the longest axis)."""
    nz, ny, nx = voxels.shape
    s = 2.0 / max(voxels.shape)
    with open(path, "wb") as f:
        f.write((f"NRRD0004\ntype: uint8\ndimension: 3\nspace dimension: 3\n"
                 f"sizes: {nx} {ny} {nz}\nspace directions: ({s},0,0) (0,{s},0) (0,0,{s})\n"
                 f"space origin: ({-1 + s / 2},{-1 + s / 2},{-1 + s / 2})\n"
                 "kinds: domain domain domain\nendian: little\nencoding: raw\n\n").encode())
        f.write(np.ascontiguousarray(voxels, dtype=np.uint8).tobytes())


CHECK_VIEW = 'Viewpoint { position 0.3 0.2 4 orientation 0 1 0 0.08 fieldOfView 0.7 }'
CHECK_CASES = {
    # A constant value: C·(1 - (1-α)^(L/u)) over the ray's length L in the box.
    "constant": (
        lambda n: np.full((n, n, n), 200, np.uint8),
        'key [0 1] color [1 0.5 0.25, 1 0.5 0.25] opacity [0.3 0.3] unitDistance 0.5',
        'valueRange 0 255', ""),
    # A ramp along x through a grey colour ramp at constant opacity.
    "ramp": (
        lambda n: np.broadcast_to((np.arange(n) * (255 // (n - 1))).astype(np.uint8),
                                  (n, n, n)),
        'key [0 1] color [0 0 0, 1 1 1] opacity [0.3 0.3] unitDistance 0.5', "", ""),
    # A translucent, headlit sphere inside the constant volume (depth-peeled in VTK).
    "sphere": (
        lambda n: np.full((n, n, n), 200, np.uint8),
        'key [0 1] color [1 0.5 0.25, 1 0.5 0.25] opacity [0.3 0.3] unitDistance 0.5',
        'valueRange 0 255',
        'Transform { translation 0.1 0 0.2 children Shape { appearance Appearance { material '
        'Material { diffuseColor 0.2 0.8 0.3 transparency 0.5 } } geometry Sphere { radius 0.5 '
        '} } }'),
}


def ray_directions(scene, width, height):
    half = math.tan(scene.field_of_view / 2) / min(width, height)
    xs = (np.arange(width) + 0.5 - width / 2) * 2 * half
    ys = (height / 2 - np.arange(height) - 0.5) * 2 * half
    gx, gy = np.meshgrid(xs, ys)
    eye = np.stack([gx, gy, -np.ones_like(gx)], axis=-1)
    dirs = eye @ scene.rotation.T
    return dirs / np.linalg.norm(dirs, axis=-1, keepdims=True)


def analytic_image(case, scene, width, height, n):
    """The compositing rule (SPEC §5) in closed form, or by fine quadrature for the ramp."""
    dirs = ray_directions(scene, width, height)
    origin = scene.position
    with np.errstate(divide="ignore", invalid="ignore"):
        t_a = (-1 - origin) / dirs
        t_b = (1 - origin) / dirs
    t0 = np.max(np.minimum(t_a, t_b), axis=-1)
    t1 = np.min(np.maximum(t_a, t_b), axis=-1)
    inside = t1 > t0
    t0, t1 = np.where(inside, t0, 0), np.where(inside, t1, 0)
    tf = scene.volume["tf"]
    sigma = -math.log(1 - tf["opacity"][0]) / tf["unitDistance"]
    color = np.array(tf["color"][:3])
    if case == "ramp":
        image = np.zeros(dirs.shape)
        transmit = np.ones(dirs.shape[:2])
        steps = 2000
        dt = (t1 - t0) / steps
        s = 2.0 / n
        for k in range(steps):
            x = origin[0] + dirs[..., 0] * (t0 + (k + 0.5) * dt)
            value = np.clip((x + 1) / s - 0.5, 0, n - 1) / (n - 1)  # clamped to the edge
            alpha = 1 - np.exp(-sigma * dt)
            image += (transmit * alpha)[..., None] * value[..., None]
            transmit *= 1 - alpha
        return image
    image = (1 - np.exp(-sigma * (t1 - t0)))[..., None] * color
    if case == "sphere":
        s = scene.surfaces[0]
        centre = s["matrix"][:3, 3]
        oc = origin - centre
        b = dirs @ oc
        disc = b * b - (oc @ oc - s["radius"] ** 2)
        hit = disc > 0
        ts = np.where(hit, -b - np.sqrt(np.where(hit, disc, 0)), 0)
        normal = origin + ts[..., None] * dirs - centre
        normal /= np.linalg.norm(normal, axis=-1, keepdims=True)
        to_light = scene.rotation @ np.array([0, 0, 1.0])  # the headlight looks along -z
        lit = np.clip(normal @ to_light, 0, None)[..., None] * np.array(s["diffuse"])
        a = 1 - s["transparency"]
        front = (1 - np.exp(-sigma * (ts - t0)))[..., None] * color
        back = (1 - np.exp(-sigma * (t1 - ts)))[..., None] * color
        through = np.exp(-sigma * (ts - t0))[..., None] * (a * lit + (1 - a) * back)
        image = np.where(hit[..., None], front + through, image)
    return image


def run_check(volscene, mappers, work, out, n, width=128, height=128):
    probes = [(height // 2, width // 2), (height // 4, width // 3),
              (3 * height // 4, 2 * width // 3)]

    def at_probes(image):
        return "; ".join(" ".join(f"{v:.3f}" for v in np.clip(image[y, x], 0, 1))
                         for y, x in probes)

    rows = []
    for case, (voxels, tf, range_field, extra) in CHECK_CASES.items():
        write_nrrd(os.path.join(work, f"{case}.nrrd"), voxels(n))
        world = os.path.join(work, f"{case}.wrl")
        headlight = "TRUE" if extra else "FALSE"
        with open(world, "w", encoding="utf-8") as f:
            f.write(f"#VRML V2.0 utf8\nNavigationInfo {{ headlight {headlight} }}\n"
                    f"{CHECK_VIEW}\nShape {{ appearance Appearance {{ texture TransferFunction "
                    f"{{ {tf} }} }} geometry Volume {{ url \"{case}.nrrd\" {range_field} }} }}\n"
                    f"{extra}\n")
        scene = Scene(world)
        truth = analytic_image(case, scene, width, height, n)
        images = {}
        for method in ("reference", "raycast", "cpuraycast", "shearwarp"):
            png = os.path.join(work, f"{case}-{method}.png")
            volscene_render(volscene, world, png, width, height, method)
            images[f"volscene {method}"] = read_rgb(png)
        for mapper in mappers:
            view = VtkView(scene, mapper, width, height, 1.0)
            png = os.path.join(work, f"{case}-vtk-{mapper}.png")
            write_png(view.render(0.0), png)
            images[f"VTK {mapper}"] = read_rgb(png)
            view.window.Finalize()
        for name, image in images.items():
            rows.append(f"| {case} | {name} | {psnr(image, truth):.1f} | {at_probes(image)} |")
        rows.append(f"| {case} | analytic |  | {at_probes(truth)} |")
    where = ", ".join(f"({y}, {x})" for y, x in probes)
    text = "\n".join([
        f"Convention check: {n}³ volumes in the box [-1, 1]³, {width}×{height}, step 1 voxel; "
        f"PSNR against the closed-form image; RGB at pixels (row, column) {where}", "",
        "| case | renderer | PSNR dB | RGB at the probes |", "|---|---|---:|---|", *rows]) + "\n"
    with open(os.path.join(out, "vtk-check.md"), "w", encoding="utf-8") as f:
        f.write(text)
    print(text)


# --- The bench ----------------------------------------------------------------------------

def run_bench(volscene, worlds, mappers, work, out, width, height, frames, orbit, repeat):
    data = os.path.join(work, "data")
    bench = os.path.join(work, "bench")
    os.makedirs(data, exist_ok=True)
    os.makedirs(bench, exist_ok=True)
    for kind in VOLUME_KINDS:
        subprocess.run([volscene, "generate", kind, os.path.join(data, f"{kind}.nrrd"),
                        "--dims", "256"], check=True, capture_output=True)
    for world in worlds:
        shutil.copy(os.path.join(ROOT, "worlds", "bench", f"{world}.wrl"), bench)
    # Interleaved: VTK and volscene alternate, repeat times over, so that the load the
    # other users of the shared cores put on the machine falls on both alike.
    order = []
    methods = ["raycast", "cpuraycast", "shearwarp"]
    for i in range(max(len(mappers), len(methods))):
        if i < len(mappers):
            order.append(("VTK", mappers[i]))
        if i < len(methods):
            order.append(("volscene", methods[i]))
    runs, summary = [], []
    frames_dir = os.path.join(out, "vtk-frames")
    os.makedirs(frames_dir, exist_ok=True)
    for world in worlds:
        path = os.path.join(bench, f"{world}.wrl")
        ref_png = os.path.join(frames_dir, f"{world}-reference.png")
        print(f"{world}: reference ...", file=sys.stderr, flush=True)
        volscene_render(volscene, path, ref_png, width, height, "reference")
        reference = read_rgb(ref_png)
        timings = {}  # (engine, name) -> [(first, median, load)]
        labels, accuracy = {}, {}
        for rep in range(repeat):
            for engine, name in order:
                load = load_average()
                png = os.path.join(frames_dir, f"{world}-{engine.lower()}-{name}.png")
                if engine == "VTK":
                    first, median, mode = time_vtk(path, name, width, height, frames, orbit, png)
                    labels[engine, name] = f"VTK {mode}"
                else:
                    orbit_png = os.path.join(work, "orbit.png")
                    first, median = volscene_render(volscene, path, orbit_png, width, height,
                                                    name, frames, orbit)
                    if rep == 0:
                        volscene_render(volscene, path, png, width, height, name)
                    labels[engine, name] = f"volscene {name}"
                if rep == 0:
                    accuracy[engine, name] = psnr(read_rgb(png), reference)
                timings.setdefault((engine, name), []).append((first, median, load))
                runs.append((world, labels[engine, name], rep, first, median, load))
                print(f"{world} {labels[engine, name]} (run {rep + 1}): first {first:.1f} ms, "
                      f"median {median:.1f} ms ({1000 / median:.2f} fps), "
                      f"PSNR {accuracy[engine, name]:.2f} dB, load {load}",
                      file=sys.stderr, flush=True)
        write_mosaic([ref_png] + [os.path.join(frames_dir, f"{world}-{e.lower()}-{n}.png")
                                  for e, n in order], os.path.join(out, f"vtk-{world}.png"))
        for key in order:
            firsts = [t[0] for t in timings[key]]
            medians = [t[1] for t in timings[key]]
            loads = sorted(float(t[2].split()[0]) for t in timings[key])
            summary.append((world, labels[key], statistics.median(firsts),
                            statistics.median(medians), accuracy[key],
                            f"{loads[0]:.2f}–{loads[-1]:.2f}"))
    with open(os.path.join(out, "vtk.csv"), "w", encoding="utf-8") as f:
        f.write("world,renderer,run,first_ms,median_ms,fps,load_1_5_15\n")
        for world, label, rep, first, median, load in runs:
            f.write(f"{world},{label},{rep + 1},{first:.1f},{median:.1f},{1000 / median:.2f},"
                    f"{load}\n")
    lines = ["| world | renderer | fps | first ms | median ms | PSNR dB vs reference | "
             "1-min load |", "|---|---|---:|---:|---:|---:|---|"]
    for world, label, first, median, accuracy_db, load in summary:
        lines.append(f"| {world} | {label} | {1000 / median:.2f} | {first:.0f} | {median:.1f} | "
                     f"{accuracy_db:.2f} | {load} |")
    text = "\n".join(lines) + "\n"
    with open(os.path.join(out, "vtk-table.md"), "w", encoding="utf-8") as f:
        f.write(text)
    print(text)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", default=os.path.join(ROOT, "docs", "bench"))
    parser.add_argument("--volscene", default=os.path.join(ROOT, "build", "volscene"))
    parser.add_argument("--size", default="512x512")
    parser.add_argument("--frames", type=int, default=11,
                        help="frames per orbit, the first included (volscene's --frames)")
    parser.add_argument("--orbit", type=float, default=3.0)
    parser.add_argument("--repeat", type=int, default=2,
                        help="interleaved runs of each renderer; the table gives their medians")
    parser.add_argument("--worlds", default=",".join(BENCH_WORLDS))
    parser.add_argument("--mappers", default="gpu,fixed,smart")
    parser.add_argument("--check", action="store_true", help="run the convention check first")
    parser.add_argument("--no-bench", action="store_true", help="only the convention check")
    parser.add_argument("--check-dims", type=int, default=128,
                        help="the check volumes' size (32 shows VTK's voxel-scale errors larger)")
    args = parser.parse_args()
    if not os.environ.get("DISPLAY") and not os.environ.get("VTK_COMPARE_XVFB"):
        if not shutil.which("xvfb-run"):
            sys.exit("vtk_compare.py: VTK's Debian build needs an X display; install xvfb xauth")
        os.environ["VTK_COMPARE_XVFB"] = "1"
        os.execvp("xvfb-run", ["xvfb-run", "-a", "-s", "-screen 0 1280x1024x24",
                               sys.executable, *sys.argv])
    if not os.access(args.volscene, os.X_OK):
        sys.exit(f"vtk_compare.py: build first ({args.volscene} is missing)")
    width, height = (int(v) for v in args.size.split("x"))
    mappers = [m for m in args.mappers.split(",") if m]
    os.makedirs(args.out, exist_ok=True)
    with tempfile.TemporaryDirectory() as work:
        print(f"vtk_compare.py: VTK {vtk.vtkVersion.GetVTKVersion()}, {os.cpu_count()} cores, "
              f"load {load_average()}", file=sys.stderr, flush=True)
        if args.check or args.no_bench:
            run_check(args.volscene, mappers, work, args.out, args.check_dims)
        if not args.no_bench:
            run_bench(args.volscene, args.worlds.split(","), mappers, work, args.out, width,
                      height, args.frames, args.orbit, args.repeat)
        print(f"vtk_compare.py: load at the end {load_average()}", file=sys.stderr)


if __name__ == "__main__":
    main()
