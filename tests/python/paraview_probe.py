"""Run by ParaView's pvpython (not by pytest): opens a solver's .xdmf the way a user does and
writes what ParaView made of it as JSON, for tests/python/test_paraview.py.

    pvpython paraview_probe.py RUN.xdmf OUT.json [--pngs DIR] [--ends] [--colour ARRAY]

For OpenDataFile (ParaView's default pick) and for each XDMF reader by name: the time values,
and at each time (with --ends: the first and the last) every leaf dataset's points, cells,
largest cell, whether the cells use each point exactly once, and its range of `kind` and
`pressure`; the block names of the hierarchy. With --pngs it also renders the last time into
DIR: the default reader's output as Points (default.png), and XDMFReader's with the walls
block hidden, coloured by pressure (fluid_pressure.png, with the colour range ParaView chose).
With --colour ARRAY it renders OpenDataFile's output coloured by ARRAY the way the GUI does when a
user picks it (range of the data), as colour.png, and records the range.
"""
import argparse
import json

from paraview import servermanager as sm
from paraview.simple import (ColorBy, CreateView, GetColorTransferFunction, OpenDataFile, Render,
                             SaveScreenshot, Show, XDMFReader, Xdmf3ReaderS, Xdmf3ReaderT)
from vtkmodules.util.numpy_support import vtk_to_numpy

cli = argparse.ArgumentParser()
cli.add_argument("xdmf")
cli.add_argument("out_json")
cli.add_argument("--pngs", default=None)
cli.add_argument("--ends", action="store_true")
cli.add_argument("--colour", default=None)
args = cli.parse_args()
xdmf, out_json, png_dir = args.xdmf, args.out_json, args.pngs

READERS = {
    "OpenDataFile": lambda: OpenDataFile(xdmf),
    "XDMFReader": lambda: XDMFReader(FileNames=[xdmf]),
    "Xdmf3ReaderS": lambda: Xdmf3ReaderS(FileName=[xdmf]),
    "Xdmf3ReaderT": lambda: Xdmf3ReaderT(FileName=[xdmf]),
}


def times_of(reader):
    values = reader.TimestepValues
    return [values] if isinstance(values, float) else list(values)


def leaves(data):
    """Every leaf dataset, in order (a reader may give one dataset, not a hierarchy: Xdmf3 does
    for a file of one series)."""
    if not data.IsA("vtkCompositeDataSet"):
        return [data]
    it = data.NewIterator()
    it.SkipEmptyNodesOff()
    it.InitTraversal()
    found = []
    while not it.IsDoneWithTraversal():
        found.append(it.GetCurrentDataObject())
        it.GoToNextItem()
    return found


def describe(ds):
    if ds is None:
        return None
    n_cells = ds.GetNumberOfCells()
    connectivity = vtk_to_numpy(ds.GetCells().GetConnectivityArray()) if n_cells else []
    arrays = {}
    for name in ("kind", "pressure"):
        a = ds.GetPointData().GetArray(name)
        arrays[name] = list(a.GetRange()) if a is not None and a.GetNumberOfTuples() else None
    return {
        "points": ds.GetNumberOfPoints(),
        "cells": n_cells,
        "max_cell_size": ds.GetMaxCellSize() if n_cells else 0,
        # Every point in exactly one cell: the sorted connectivity is 0 .. n-1.
        "each_point_once": bool(n_cells == ds.GetNumberOfPoints()
                                and sorted(int(i) for i in connectivity) == list(range(n_cells))),
        "kind": arrays["kind"],
        "pressure": arrays["pressure"],
    }


def hierarchy_names(reader):
    """The names ParaView's block selectors use: the children of the hierarchy's root."""
    h = reader.GetDataInformation().DataInformation.GetHierarchy()
    if h is None:  # one dataset, no hierarchy
        return []
    root = h.GetRootNode()
    return [h.GetNodeName(c) for c in h.GetChildNodes(root, False)]


result = {}
made = {}
for name, make in READERS.items():
    reader = make()
    made[name] = reader
    steps = []
    times = times_of(reader)
    for t in ([times[0], times[-1]] if args.ends else times):
        reader.UpdatePipeline(t)
        data = sm.Fetch(reader)
        steps.append({"time": t, "names": hierarchy_names(reader),
                      "leaves": [describe(ds) for ds in leaves(data)]})
    result[name] = {"reader": reader.GetXMLName(), "times": times_of(reader), "steps": steps}


def render(reader, png, blocks=None, color=None, visible_range=True):
    t = times_of(reader)[-1]
    reader.UpdatePipeline(t)
    view = CreateView("RenderView")
    view.ViewSize = [800, 450]
    view.OrientationAxesVisibility = 0
    view.UseColorPaletteForBackground = 0
    view.Background = [1.0, 1.0, 1.0]
    view.ViewTime = t
    shown = Show(reader, view)
    shown.SetRepresentationType("Points")
    shown.PointSize = 2
    if blocks is not None:
        shown.BlockSelectors = blocks
    info = {}
    view.ResetCamera()
    if color:
        ColorBy(shown, ("POINTS", color))
        Render(view)
        if visible_range:
            # What a user's "Rescale to Visible Data Range" gives: the range of what is shown.
            shown.RescaleTransferFunctionToVisibleRange(view)
        else:
            # What picking the array in the GUI gives: the range of the data.
            shown.RescaleTransferFunctionToDataRange(False, True)
        lut = GetColorTransferFunction(color)
        info = {"range": [lut.RGBPoints[0], lut.RGBPoints[-4]]}
    else:
        ColorBy(shown, None)
        shown.AmbientColor = shown.DiffuseColor = [0.1, 0.2, 0.6]
    Render(view)
    SaveScreenshot(png, view, ImageResolution=[800, 450])
    return info


if png_dir and args.colour:
    result["render"] = {"colour": render(made["OpenDataFile"], png_dir + "/colour.png", color=args.colour,
                                         visible_range=False)}
elif png_dir:
    result["render"] = {
        "default": render(made["OpenDataFile"], png_dir + "/default.png"),
        "fluid_pressure": render(made["XDMFReader"], png_dir + "/fluid_pressure.png",
                                 blocks=["/Root/fluid"], color="pressure"),
    }

with open(out_json, "w") as f:
    json.dump(result, f)
