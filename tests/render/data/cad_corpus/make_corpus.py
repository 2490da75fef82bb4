#!/usr/bin/env python3
"""Writes the CAD/robot-tool VRML97 corpus that render_coin_reference_test compares with Coin3D.

The files mimic what FreeCAD's robot library, OpenHRP/choreonoid models and CAD exporters write: deep
Transform nesting in millimetres, PROTO robots, ccw/convex FALSE polygons, per-face colours, DEF/USE
instancing and grouping nodes. Deterministic: re-running rewrites the same bytes.
Usage: tests/render/data/cad_corpus/make_corpus.py   (writes next to itself)
"""
import math
import os

HERE = os.path.dirname(os.path.abspath(__file__))


def fmt(v):
    return " ".join("%.6g" % x for x in v)


def prism(n, radius, height, z0=0.0, ccw=True):
    """A convex n-gon prism as (points, polygons): caps of n corners, n quads around."""
    pts = []
    for z in (z0, z0 + height):
        for i in range(n):
            a = 2 * math.pi * i / n
            pts.append((radius * math.cos(a), radius * math.sin(a), z))
    polys = [list(range(n - 1, -1, -1)), list(range(n, 2 * n))]
    for i in range(n):
        j = (i + 1) % n
        polys.append([i, j, n + j, n + i])
    if not ccw:
        polys = [list(reversed(p)) for p in polys]
    return pts, polys


def ifs(pts, polys, extra="", indent="      "):
    idx = " ".join(" ".join(str(i) for i in p) + " -1" for p in polys)
    return (f"{indent}geometry IndexedFaceSet {{\n{indent}  {extra}\n"
            f"{indent}  coord Coordinate {{ point [ {', '.join(fmt(p) for p in pts)} ] }}\n"
            f"{indent}  coordIndex [ {idx} ]\n{indent}}}\n")


def material(rgb):
    return f"appearance Appearance {{ material Material {{ diffuseColor {fmt(rgb)} }} }}"


def freecad_deep():
    # FreeCAD's robot library (Kuka) style: one Transform per part placement, nested 48 deep, millimetres.
    out = ["#VRML V2.0 utf8\n", "# FreeCAD-style export: 48 nested part Transforms, units millimetres\n"]
    depth = 48
    for level in range(depth):
        a = 0.05 * (level % 7) - 0.1
        out.append(f"DEF Part{level:02d} Transform {{\n  translation 0 {3 + level % 3} 40\n"
                   f"  rotation 0 0 1 {a:.4f}\n  scale 1 1 1\n  scaleOrientation 0 0 1 0\n  center 0 0 0\n"
                   f"  children [\n")
        pts, polys = prism(6, 20 + level % 5, 35)
        out.append(f"    Shape {{\n      {material((0.2 + 0.01 * level, 0.4, 0.8))}\n")
        out.append(ifs(pts, polys, "solid TRUE creaseAngle 0.5"))
        out.append("    }\n")
    out.append("  ] }\n" * depth)
    return "".join(out)


HUMANOID_PROTOS = """PROTO Joint [
  exposedField     SFVec3f      center              0 0 0
  exposedField     MFNode       children            [ ]
  exposedField     MFFloat      llimit              [ ]
  exposedField     MFFloat      lvlimit             [ ]
  exposedField     SFRotation   limitOrientation    0 0 1 0
  exposedField     SFString     name                ""
  exposedField     SFRotation   rotation            0 0 1 0
  exposedField     SFVec3f      scale               1 1 1
  exposedField     SFRotation   scaleOrientation    0 0 1 0
  exposedField     MFFloat      stiffness           [ 0 0 0 ]
  exposedField     SFVec3f      translation         0 0 0
  exposedField     MFFloat      ulimit              [ ]
  exposedField     MFFloat      uvlimit             [ ]
  exposedField     SFString     jointType           ""
  exposedField     SFInt32      jointId             -1
  exposedField     SFVec3f      jointAxis           0 0 1
  exposedField     SFFloat      gearRatio           1
  exposedField     SFFloat      rotorInertia        0
  exposedField     SFFloat      rotorResistor       0
  exposedField     SFFloat      torqueConst         1
  exposedField     SFFloat      encoderPulse        1
]
{
  Transform {
    center           IS center
    children         IS children
    rotation         IS rotation
    scale            IS scale
    scaleOrientation IS scaleOrientation
    translation      IS translation
  }
}

PROTO Segment [
  field           SFVec3f     bboxCenter        0 0 0
  field           SFVec3f     bboxSize          -1 -1 -1
  exposedField    SFVec3f     centerOfMass      0 0 0
  exposedField    MFNode      children          [ ]
  exposedField    SFNode      coord             NULL
  exposedField    MFNode      displacers        [ ]
  exposedField    SFFloat     mass              0
  exposedField    MFFloat     momentsOfInertia  [ 0 0 0 0 0 0 0 0 0 ]
  exposedField    SFString    name              ""
  eventIn         MFNode      addChildren
  eventIn         MFNode      removeChildren
]
{
  Group {
    addChildren    IS addChildren
    bboxCenter     IS bboxCenter
    bboxSize       IS bboxSize
    children       IS children
    removeChildren IS removeChildren
  }
}

PROTO Humanoid [
  field           SFVec3f    bboxCenter            0 0 0
  field           SFVec3f    bboxSize              -1 -1 -1
  exposedField    SFVec3f    center                0 0 0
  exposedField    MFNode     humanoidBody          [ ]
  exposedField    MFString   info                  [ ]
  exposedField    MFNode     joints                [ ]
  exposedField    SFString   name                  ""
  exposedField    SFRotation rotation              0 0 1 0
  exposedField    SFVec3f    scale                 1 1 1
  exposedField    SFRotation scaleOrientation      0 0 1 0
  exposedField    MFNode     segments              [ ]
  exposedField    MFNode     sites                 [ ]
  exposedField    SFVec3f    translation           0 0 0
  exposedField    SFString   version               "1.1"
  exposedField    MFNode     viewpoints            [ ]
]
{
  Transform {
    bboxCenter       IS bboxCenter
    bboxSize         IS bboxSize
    center           IS center
    rotation         IS rotation
    scale            IS scale
    scaleOrientation IS scaleOrientation
    translation      IS translation
    children [
      Group { children IS viewpoints }
      Group { children IS humanoidBody }
    ]
  }
}

PROTO AccelerationSensor [
  exposedField SFVec3f    maxAcceleration -1 -1 -1
  exposedField SFVec3f    translation 0 0 0
  exposedField SFRotation rotation 0 0 1 0
  exposedField SFInt32    sensorId -1
]
{
  Transform { translation IS translation rotation IS rotation }
}
"""

# PA10-like 7-axis arm: joint name, type, axis, offset from the parent joint (metres), limits (rad).
PA10_JOINTS = [
    ("J1", "rotate", (0, 0, 1), (0, 0, 0.117), 3.14),
    ("J2", "rotate", (0, 1, 0), (0, 0, 0.2), 1.76),
    ("J3", "rotate", (0, 0, 1), (0, 0, 0.2), 3.14),
    ("J4", "rotate", (0, 1, 0), (0, 0, 0.25), 2.53),
    ("J5", "rotate", (0, 0, 1), (0, 0, 0.24), 4.71),
    ("J6", "rotate", (0, 1, 0), (0, 0, 0.24), 2.88),
    ("J7", "rotate", (0, 0, 1), (0, 0, 0.08), 4.71),
]


def openhrp_pa10():
    out = ["#VRML V2.0 utf8\n", "# OpenHRP/choreonoid-style model of a PA10-like 7-axis arm\n", HUMANOID_PROTOS]
    out.append('DEF PA10 Humanoid {\n  name "PA10"\n  version "1.1"\n  humanoidBody [\n')
    # A fixed base joint with a base segment, then the 7 revolute joints nested.
    out.append('  DEF BASE Joint {\n    jointType "fixed"\n    children [\n'
               '      DEF BASE_LINK Segment {\n        mass 10\n        centerOfMass 0 0 0.05\n'
               '        momentsOfInertia [ 0.05 0 0 0 0.05 0 0 0 0.04 ]\n        children [\n'
               '          Transform { translation 0 0 0.05 children Shape { '
               + material((0.3, 0.3, 0.3)) + ' geometry Box { size 0.2 0.2 0.1 } } }\n'
               '        ]\n      }\n')
    for k, (name, jtype, axis, offset, limit) in enumerate(PA10_JOINTS):
        pad = "  " * (k + 3)
        length = PA10_JOINTS[k + 1][3][2] if k + 1 < len(PA10_JOINTS) else 0.05
        pts, polys = prism(8, 0.045 - 0.004 * k, length)
        out.append(f"{pad}DEF {name} Joint {{\n{pad}  jointType \"{jtype}\"\n{pad}  jointId {k}\n"
                   f"{pad}  jointAxis {fmt(axis)}\n{pad}  translation {fmt(offset)}\n"
                   f"{pad}  ulimit [ {limit} ]\n{pad}  llimit [ {-limit} ]\n"
                   f"{pad}  uvlimit [ 1.0 ]\n{pad}  lvlimit [ -1.0 ]\n{pad}  children [\n")
        out.append(f"{pad}    DEF {name}_LINK Segment {{\n{pad}      mass {3.0 - 0.3 * k:.2f}\n"
                   f"{pad}      centerOfMass 0 0 {length / 2:.4f}\n"
                   f"{pad}      momentsOfInertia [ 0.02 0 0 0 0.02 0 0 0 0.005 ]\n{pad}      children [\n"
                   f"{pad}        Shape {{\n{pad}          {material((0.9, 0.9 - 0.1 * k, 0.2))}\n")
        out.append(ifs(pts, polys, "creaseAngle 0.8", pad + "          "))
        out.append(f"{pad}        }}\n{pad}      ]\n{pad}    }}\n")
    out.append("".join("  " * (k + 3) + "  ]\n" + "  " * (k + 3) + "}\n" for k in reversed(range(len(PA10_JOINTS)))))
    out.append("    ]\n  }\n  ]\n")
    out.append("  joints [ " + " ".join(f"USE {j[0]}" for j in PA10_JOINTS) + " ]\n")
    out.append("  segments [ USE BASE_LINK " + " ".join(f"USE {j[0]}_LINK" for j in PA10_JOINTS) + " ]\n}\n")
    return "".join(out)


def cad_ccw_convex_false():
    # An exporter that winds clockwise and marks its polygons non-convex: L, U and star outlines.
    def outline(points2d, z):
        return [(x, y, z) for x, y in points2d]
    l_shape = [(0, 0), (3, 0), (3, 1), (1, 1), (1, 3), (0, 3)]
    u_shape = [(0, 0), (3, 0), (3, 3), (2, 3), (2, 1), (1, 1), (1, 3), (0, 3)]
    star = [((1.0 if i % 2 == 0 else 0.4) * math.cos(math.pi * i / 5), (1.0 if i % 2 == 0 else 0.4) *
             math.sin(math.pi * i / 5)) for i in range(10)]
    out = ["#VRML V2.0 utf8\n", "# ccw FALSE, convex FALSE, solid FALSE: clockwise non-convex faces\n"]
    for k, shape in enumerate((l_shape, u_shape, star)):
        pts = outline(shape, 0.0)
        polys = [list(reversed(range(len(shape))))]
        out.append(f"Transform {{ translation {4 * k} 0 0 children Shape {{\n  {material((0.8, 0.2, 0.2))}\n")
        out.append(ifs(pts, polys, "ccw FALSE convex FALSE solid FALSE", "  "))
        out.append("} }\n")
    # A non-convex prism (L profile extruded) with clockwise faces.
    n = len(l_shape)
    pts = outline(l_shape, 0.0) + outline(l_shape, 2.0)
    polys = [list(range(n)), list(range(2 * n - 1, n - 1, -1))]
    for i in range(n):
        j = (i + 1) % n
        polys.append([n + i, n + j, j, i])
    out.append("Transform { translation 0 6 0 children Shape {\n")
    out.append(ifs(pts, polys, "ccw FALSE convex FALSE creaseAngle 0", "  "))
    out.append("} }\n")
    return "".join(out)


def per_face_colours():
    pts, polys = prism(5, 1.0, 0.5)
    colours = [(i / 7.0, 1 - i / 7.0, 0.5) for i in range(len(polys))]
    idx = " ".join(str(i) for i in range(len(polys)))
    extra = (f"colorPerVertex FALSE color Color {{ color [ {', '.join(fmt(c) for c in colours)} ] }} "
             f"colorIndex [ {idx} ] normalPerVertex FALSE")
    out = ["#VRML V2.0 utf8\n", "# one colour per face (colorPerVertex FALSE, colorIndex), flat normals\n"]
    out.append("Shape {\n" + ifs(pts, polys, extra, "  ") + "}\n")
    # Per-vertex colours without an index, on a second shape.
    pts2, polys2 = prism(4, 0.5, 1.0, 1.0)
    vcol = [(i / 8.0, 0.2, 1 - i / 8.0) for i in range(len(pts2))]
    out.append("Transform { translation 3 0 0 children Shape {\n" +
               ifs(pts2, polys2, f"color Color {{ color [ {', '.join(fmt(c) for c in vcol)} ] }}", "  ") + "} }\n")
    return "".join(out)


def mm_bracket():
    # A bracket in millimetres (120 x 80 x 6 plate with an upright), the way most CAD exporters write.
    plate = [(0, 0), (120, 0), (120, 80), (0, 80)]
    upright = [(0, 0), (120, 0), (120, 6), (0, 6)]
    out = ["#VRML V2.0 utf8\n", "# units: millimetres (no unit in VRML; the exporter wrote mm)\n"]
    for k, (profile, height, T) in enumerate(((plate, 6, "0 0 0"), (upright, 60, "0 74 6"))):
        n = len(profile)
        pts = [(x, y, 0) for x, y in profile] + [(x, y, height) for x, y in profile]
        polys = [list(range(n - 1, -1, -1)), list(range(n, 2 * n))]
        for i in range(n):
            j = (i + 1) % n
            polys.append([i, j, n + j, n + i])
        out.append(f"Transform {{ translation {T} children Shape {{\n  {material((0.6, 0.6, 0.65))}\n")
        out.append(ifs(pts, polys, "", "  "))
        out.append("} }\n")
    return "".join(out)


def def_use_instancing():
    pts, polys = prism(12, 0.01, 0.004)
    out = ["#VRML V2.0 utf8\n", "# one bolt geometry, DEF once and USEd 24 times\n"]
    out.append("Transform { children DEF Bolt Shape {\n  " + material((0.7, 0.7, 0.7)) + "\n" + ifs(pts, polys, "", "  ") + "} }\n")
    for i in range(1, 24):
        out.append(f"Transform {{ translation {0.03 * (i % 6):.3f} {0.03 * (i // 6):.3f} 0 "
                   f"rotation 1 0 0 {0.1 * i:.2f} children USE Bolt }}\n")
    return "".join(out)


def heavy_use():
    # A CAD assembly's fastener pattern: one 796-triangle gear DEF'd once, a row of 10 USEs DEF'd and USEd 20
    # times (200 drawn copies), one more mirrored and stretched, and its faces once more under another Material.
    pts, polys = prism(200, 0.02, 0.008)
    faces = ifs(pts, polys, "", "    ").replace("geometry IndexedFaceSet", "geometry DEF GearFaces IndexedFaceSet")
    out = ["#VRML V2.0 utf8\n", "# one gear geometry drawn 202 times through nested DEF/USE\n"]
    out.append("DEF Row Transform { children [\n")
    out.append("  DEF Gear Shape {\n    " + material((0.6, 0.6, 0.62)) + "\n" + faces + "  }\n")
    for i in range(1, 10):
        out.append(f"  Transform {{ translation {0.05 * i:.2f} 0 0 rotation 0 0 1 {0.05 * i:.2f} children USE Gear }}\n")
    out.append("] }\n")
    for j in range(1, 20):
        out.append(f"Transform {{ translation 0 {0.05 * j:.2f} {0.001 * j:.3f} children USE Row }}\n")
    out.append("Transform { translation -0.1 0 0 scale -1 2 0.5 children USE Gear }\n")
    out.append("Transform { translation -0.2 0 0 children Shape { " + material((0.9, 0.2, 0.1)) +
               " geometry USE GearFaces } }\n")
    return "".join(out)


def grouping_nodes():
    box = "Shape { geometry Box { size %s } }"
    return ("#VRML V2.0 utf8\n# Switch, Collision, Anchor, Billboard and Group as CAD viewers export them\n"
            "Switch { whichChoice 1 choice [ " + box % "9 9 9" + " Transform { translation 1 0 0 children "
            + box % "0.5 0.5 0.5" + " } ] }\n"
            "Switch { whichChoice -1 choice [ " + box % "9 9 9" + " ] }\n"
            "Collision { collide FALSE proxy " + box % "9 9 9" + " children [ Transform { translation 0 2 0 children "
            + box % "0.25 0.5 1" + " } ] }\n"
            "Anchor { url \"part.wrl\" children [ Transform { translation 0 0 3 children " + box % "1 1 1" + " } ] }\n"
            "Billboard { axisOfRotation 0 0 0 children [ Transform { translation -2 0 0 children "
            + box % "0.1 0.2 0.3" + " } ] }\n"
            "Group { children [ Transform { translation 0 -2 0 children " + box % "1 2 3" + " } ] }\n")


def extrusions():
    # Extrusion as exporters write swept parts: the default box, a tube bent along an arc with a varying scale
    # and a twist, and a non-convex L profile (non-convex caps).
    circle = [(math.cos(2 * math.pi * k / 16), math.sin(2 * math.pi * k / 16)) for k in range(16)]
    circle.append(circle[0])  # closed exactly, as exporters write it
    arc = [(math.sin(0.15 * i), 1 - math.cos(0.15 * i), 0.2 * i) for i in range(9)]
    scales = [(0.2 + 0.02 * i, 0.2 + 0.01 * i) for i in range(9)]
    twist = [(0, 1, 0, 0.1 * i) for i in range(9)]
    l_profile = [(0, 0), (3, 0), (3, 1), (1, 1), (1, 3), (0, 3), (0, 0)]
    out = ["#VRML V2.0 utf8\n", "# Extrusion: default, bent tube with scale and orientation per spine point, L profile\n"]
    out.append("Shape { " + material((0.5, 0.7, 0.3)) + " geometry Extrusion { } }\n")
    out.append("Transform { translation 4 0 0 children Shape { geometry Extrusion {\n"
               f"  crossSection [ {', '.join(fmt(c) for c in circle)} ]\n"
               f"  spine [ {', '.join(fmt(p) for p in arc)} ]\n"
               f"  scale [ {', '.join(fmt(c) for c in scales)} ]\n"
               f"  orientation [ {', '.join(fmt(c) for c in twist)} ]\n"
               "  creaseAngle 1.0 } } }\n")
    out.append("Transform { translation -6 0 0 children Shape { geometry Extrusion {\n"
               f"  crossSection [ {', '.join(fmt(c) for c in l_profile)} ]\n"
               "  spine [ 0 0 0, 0 0.5 0, 0 2 0 ] convex FALSE solid FALSE } } }\n")
    return "".join(out)


FILES = {
    "extrusions.wrl": extrusions,
    "freecad_deep_nesting_mm.wrl": freecad_deep,
    "openhrp_pa10.wrl": openhrp_pa10,
    "cad_ccw_convex_false.wrl": cad_ccw_convex_false,
    "per_face_colours.wrl": per_face_colours,
    "mm_bracket.wrl": mm_bracket,
    "def_use_instancing.wrl": def_use_instancing,
    "grouping_nodes.wrl": grouping_nodes,
    "heavy_use.wrl": heavy_use,
}

if __name__ == "__main__":
    for name, make in FILES.items():
        with open(os.path.join(HERE, name), "w") as f:
            f.write(make())
