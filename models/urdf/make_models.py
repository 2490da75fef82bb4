#!/usr/bin/env python3
"""Writes the project's own URDF robots and their link meshes (run from anywhere; writes beside this file).

  ur5/        a UR5 from Universal Robots' published DH parameters (d1 0.089159, a2 -0.425, a3 -0.39225,
              d4 0.10915, d5 0.09465, d6 0.0823), written as xyz/rpy joint origins the way Universal Robots'
              own description does; package.xml names the package "arkin_ur5" so package:// resolves.
  kr6/        a 6R industrial arm with a spherical wrist, dimensions of the KUKA KR 6 R900 class from the
              maker's data sheet (base-to-A2 0.400 m, A1-A2 offset 0.025 m, A2-A3 0.455 m, A3-A4 offset 0.035 m,
              A3-wrist 0.420 m, wrist-flange 0.080 m); package "arkin_kr6".

Meshes are simple link shapes (cylinders and boxes), in every format the loaders take, so the tests see each:
binary STL in metres, ASCII STL in millimetres (the URDF says scale="0.001 0.001 0.001"), Wavefront OBJ,
COLLADA in millimetres (<unit meter="0.001">, Z_UP) and COLLADA in metres with Y_UP. Inertias: solid
cylinders of each link's mass about its centre of mass (approximations; the published masses are totals).
"""
import math
import os
import struct
import sys

HERE = os.path.dirname(os.path.abspath(__file__))  # --out DIR writes there instead (the test compares)


# ---- geometry: triangle lists [(p0, p1, p2)], counter-clockwise seen from outside ----
def cylinder(radius, p0, p1, segments=24):
    ax = [p1[i] - p0[i] for i in range(3)]
    length = math.sqrt(sum(a * a for a in ax))
    w = [a / length for a in ax]
    helper = [1.0, 0.0, 0.0] if abs(w[0]) < 0.9 else [0.0, 1.0, 0.0]
    u = cross(helper, w)
    n = math.sqrt(sum(a * a for a in u))
    u = [a / n for a in u]
    v = cross(w, u)
    ring = lambda c, k: tuple(c[i] + radius * (math.cos(2 * math.pi * k / segments) * u[i] +
                                          math.sin(2 * math.pi * k / segments) * v[i]) for i in range(3))
    tris = []
    for k in range(segments):
        a0, a1 = ring(p0, k), ring(p0, k + 1)
        b0, b1 = ring(p1, k), ring(p1, k + 1)
        p0t, p1t = tuple(p0), tuple(p1)
        tris += [(a0, a1, b1), (a0, b1, b0), (p1t, b0, b1), (p0t, a1, a0)]
    return tris


def box(lo, hi):
    x0, y0, z0 = lo
    x1, y1, z1 = hi
    c = [(x0, y0, z0), (x1, y0, z0), (x1, y1, z0), (x0, y1, z0), (x0, y0, z1), (x1, y0, z1), (x1, y1, z1), (x0, y1, z1)]
    quads = [(0, 3, 2, 1), (4, 5, 6, 7), (0, 1, 5, 4), (2, 3, 7, 6), (1, 2, 6, 5), (0, 4, 7, 3)]
    tris = []
    for a, b, cc, d in quads:
        tris += [(c[a], c[b], c[cc]), (c[a], c[cc], c[d])]
    return tris


def cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def scaled(tris, s):
    return [tuple(tuple(c * s for c in p) for p in t) for t in tris]


# ---- writers ----
def write_stl_binary(path, tris):
    with open(path, "wb") as f:
        f.write(b"arkin generated link mesh".ljust(80, b" "))
        f.write(struct.pack("<I", len(tris)))
        for t in tris:
            f.write(struct.pack("<3f", 0, 0, 0))
            for p in t:
                f.write(struct.pack("<3f", *p))
            f.write(b"\0\0")


def write_stl_ascii(path, tris, name):
    with open(path, "w") as f:
        f.write("solid %s\n" % name)
        for t in tris:
            f.write("  facet normal 0 0 0\n    outer loop\n")
            for p in t:
                f.write("      vertex %.6f %.6f %.6f\n" % p)
            f.write("    endloop\n  endfacet\n")
        f.write("endsolid %s\n" % name)


def write_obj(path, tris):
    with open(path, "w") as f:
        f.write("# arkin generated link mesh (metres)\n")
        for t in tris:
            for p in t:
                f.write("v %.6f %.6f %.6f\n" % p)
        for i in range(len(tris)):
            f.write("f %d %d %d\n" % (3 * i + 1, 3 * i + 2, 3 * i + 3))


def write_dae(path, tris, meter, up_axis, color):
    positions = " ".join("%.6f %.6f %.6f" % p for t in tris for p in t)
    indices = " ".join(str(i) for i in range(3 * len(tris)))
    with open(path, "w") as f:
        f.write(f"""<?xml version="1.0" encoding="utf-8"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
  <asset><unit name="{'millimeter' if meter == 0.001 else 'meter'}" meter="{meter}"/><up_axis>{up_axis}</up_axis></asset>
  <library_effects><effect id="paint"><profile_COMMON><technique sid="common"><lambert>
    <diffuse><color>{color[0]} {color[1]} {color[2]} 1</color></diffuse>
  </lambert></technique></profile_COMMON></effect></library_effects>
  <library_materials><material id="paint_material"><instance_effect url="#paint"/></material></library_materials>
  <library_geometries><geometry id="link" name="link"><mesh>
    <source id="link-positions"><float_array id="link-array" count="{9 * len(tris)}">{positions}</float_array>
      <technique_common><accessor source="#link-array" count="{3 * len(tris)}" stride="3">
        <param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/>
      </accessor></technique_common></source>
    <vertices id="link-vertices"><input semantic="POSITION" source="#link-positions"/></vertices>
    <triangles material="paint" count="{len(tris)}"><input semantic="VERTEX" source="#link-vertices" offset="0"/>
      <p>{indices}</p></triangles>
  </mesh></geometry></library_geometries>
  <library_visual_scenes><visual_scene id="scene"><node id="link_node">
    <instance_geometry url="#link"><bind_material><technique_common>
      <instance_material symbol="paint" target="#paint_material"/>
    </technique_common></bind_material></instance_geometry>
  </node></visual_scene></library_visual_scenes>
  <scene><instance_visual_scene url="#scene"/></scene>
</COLLADA>
""")


def y_up(tris):
    """Link-frame (Z up) triangles as a Y_UP file stores them: file (x, y, z) = link (x, z, -y)."""
    return [tuple((p[0], p[2], -p[1]) for p in t) for t in tris]


def cylinder_inertia(mass, radius, length, along):
    """Solid cylinder about its centre: (ixx, iyy, izz) with its axis along x, y or z."""
    axial = 0.5 * mass * radius * radius
    transverse = mass * (3 * radius * radius + length * length) / 12.0
    return tuple(axial if a == along else transverse for a in "xyz")


def inertial(mass, com, radius, length, along):
    ixx, iyy, izz = cylinder_inertia(mass, radius, length, along)
    return (f'    <inertial><origin xyz="{com[0]} {com[1]} {com[2]}" rpy="0 0 0"/><mass value="{mass}"/>\n'
            f'      <inertia ixx="{ixx:.6g}" ixy="0" ixz="0" iyy="{iyy:.6g}" iyz="0" izz="{izz:.6g}"/></inertial>\n')


def package_xml(folder, name, description):
    with open(os.path.join(folder, "package.xml"), "w") as f:
        f.write(f"""<?xml version="1.0"?>
<package format="3">
  <name>{name}</name>
  <version>0.1.0</version>
  <description>{description}</description>
  <maintainer email="dev@arkin.invalid">arkin</maintainer>
  <license>Apache-2.0</license>
</package>
""")


HALF_PI = "1.570796326794897"


def make_ur5():
    folder = os.path.join(HERE, "ur5")
    meshes = os.path.join(folder, "meshes")
    os.makedirs(meshes, exist_ok=True)
    package_xml(folder, "arkin_ur5", "UR5 from the published DH parameters, meshes made by arkin")
    # Link frames as Universal Robots' description places them (upper arm and forearm frames have z along the link).
    write_stl_binary(os.path.join(meshes, "base.stl"), cylinder(0.075, (0, 0, 0), (0, 0, 0.086)))
    shoulder = cylinder(0.06, (0, 0, -0.06), (0, 0, 0.06)) + cylinder(0.058, (0, 0, 0), (0, 0.14, 0))
    write_dae(os.path.join(meshes, "shoulder.dae"), scaled(shoulder, 1000.0), 0.001, "Z_UP", (0.45, 0.65, 0.85))
    upper = (cylinder(0.058, (0, -0.07, 0), (0, 0.07, 0)) + cylinder(0.045, (0, 0, 0), (0, 0, 0.425)) +
             cylinder(0.05, (0, -0.07, 0.425), (0, 0.07, 0.425)))
    write_obj(os.path.join(meshes, "upper_arm.obj"), upper)
    forearm = cylinder(0.038, (0, 0, 0), (0, 0, 0.39225)) + cylinder(0.04, (0, -0.06, 0.39225), (0, 0.05, 0.39225))
    write_stl_ascii(os.path.join(meshes, "forearm_mm.stl"), scaled(forearm, 1000.0), "forearm")
    wrist_1 = cylinder(0.035, (0, 0, 0), (0, 0.093, 0)) + cylinder(0.036, (0, 0.093, -0.05), (0, 0.093, 0.05))
    write_dae(os.path.join(meshes, "wrist_1.dae"), y_up(wrist_1), 1.0, "Y_UP", (0.45, 0.65, 0.85))
    wrist_2 = cylinder(0.035, (0, 0, 0), (0, 0, 0.09465)) + cylinder(0.036, (0, -0.05, 0.09465), (0, 0.05, 0.09465))
    write_stl_binary(os.path.join(meshes, "wrist_2.stl"), wrist_2)
    write_obj(os.path.join(meshes, "wrist_3.obj"), cylinder(0.032, (0, 0, 0), (0, 0.0823, 0)))

    def link(name, mesh, mass, com, radius, length, along, material, scale=None, collision=None):
        s = f'  <link name="{name}">\n'
        scale_attr = f' scale="{scale}"' if scale else ""
        s += (f'    <visual><origin xyz="0 0 0" rpy="0 0 0"/>'
              f'<geometry><mesh filename="package://arkin_ur5/meshes/{mesh}"{scale_attr}/></geometry>'
              f'<material name="{material}"/></visual>\n')
        if collision:
            s += f'    <collision><origin xyz="{collision[0]}" rpy="0 0 0"/><geometry>{collision[1]}</geometry></collision>\n'
        s += inertial(mass, com, radius, length, along) + "  </link>\n"
        return s

    def joint(name, parent, child, xyz, rpy, axis, effort, velocity=3.15):
        return (f'  <joint name="{name}" type="revolute">\n    <parent link="{parent}"/><child link="{child}"/>\n'
                f'    <origin xyz="{xyz}" rpy="{rpy}"/><axis xyz="{axis}"/>\n'
                f'    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="{effort}" velocity="{velocity}"/>\n'
                f'    <dynamics damping="0.0" friction="0.0"/>\n  </joint>\n')

    urdf = '<?xml version="1.0"?>\n<!-- Written by models/urdf/make_models.py: a UR5 as xyz/rpy joint origins. -->\n'
    urdf += '<robot name="ur5">\n'
    urdf += '  <material name="ur_blue"><color rgba="0.45 0.65 0.85 1"/></material>\n'
    urdf += '  <material name="ur_grey"><color rgba="0.72 0.72 0.74 1"/></material>\n'
    urdf += '  <link name="world"/>\n'
    urdf += link("base_link", "base.stl", 4.0, (0, 0, 0.03), 0.075, 0.086, "z", "ur_grey")
    urdf += link("shoulder_link", "shoulder.dae", 3.7, (0, 0, 0), 0.06, 0.178, "z", "ur_blue")
    urdf += link("upper_arm_link", "upper_arm.obj", 8.393, (0, 0, 0.28), 0.054, 0.425, "z", "ur_grey",
                 collision=("0 0 0.2125", '<cylinder radius="0.06" length="0.425"/>'))
    urdf += link("forearm_link", "forearm_mm.stl", 2.275, (0, 0, 0.25), 0.06, 0.39225, "z", "ur_grey",
                 scale="0.001 0.001 0.001")
    urdf += link("wrist_1_link", "wrist_1.dae", 1.219, (0, 0, 0), 0.06, 0.12, "y", "ur_blue")
    urdf += link("wrist_2_link", "wrist_2.stl", 1.219, (0, 0, 0), 0.06, 0.12, "z", "ur_blue",
                 collision=("0 0 0", '<mesh filename="package://arkin_ur5/meshes/wrist_2.stl"/>'))
    urdf += link("wrist_3_link", "wrist_3.obj", 0.1879, (0, 0, 0), 0.0375, 0.0345, "y", "ur_grey")
    urdf += '  <link name="tool0"/>\n'
    urdf += ('  <joint name="world_joint" type="fixed"><parent link="world"/><child link="base_link"/>'
             '<origin xyz="0 0 0" rpy="0 0 0"/></joint>\n')
    urdf += joint("shoulder_pan_joint", "base_link", "shoulder_link", "0 0 0.089159", "0 0 0", "0 0 1", 150)
    urdf += joint("shoulder_lift_joint", "shoulder_link", "upper_arm_link", "0 0.13585 0", f"0 {HALF_PI} 0", "0 1 0", 150)
    urdf += joint("elbow_joint", "upper_arm_link", "forearm_link", "0 -0.1197 0.425", "0 0 0", "0 1 0", 150)
    urdf += joint("wrist_1_joint", "forearm_link", "wrist_1_link", "0 0 0.39225", f"0 {HALF_PI} 0", "0 1 0", 28)
    urdf += joint("wrist_2_joint", "wrist_1_link", "wrist_2_link", "0 0.093 0", "0 0 0", "0 0 1", 28)
    urdf += joint("wrist_3_joint", "wrist_2_link", "wrist_3_link", "0 0 0.09465", "0 0 0", "0 1 0", 28)
    urdf += ('  <joint name="tool0_fixed_joint" type="fixed"><parent link="wrist_3_link"/><child link="tool0"/>'
             f'<origin xyz="0 0.0823 0" rpy="-{HALF_PI} 0 0"/></joint>\n')
    urdf += "</robot>\n"
    with open(os.path.join(folder, "ur5.urdf"), "w") as f:
        f.write(urdf)


def make_kr6():
    folder = os.path.join(HERE, "kr6")
    meshes = os.path.join(folder, "meshes")
    os.makedirs(meshes, exist_ok=True)
    package_xml(folder, "arkin_kr6", "A KR 6 R900-class 6R arm with a spherical wrist, meshes made by arkin")
    # Zero pose: upper arm vertical, forearm horizontal along x; A1 z, A2 y, A3 y, A4 x, A5 y, A6 x.
    write_obj(os.path.join(meshes, "base.obj"), cylinder(0.11, (0, 0, 0), (0, 0, 0.20)))
    write_stl_binary(os.path.join(meshes, "link_1.stl"),
                     box((-0.09, -0.09, 0.0), (0.09, 0.09, 0.30)) + cylinder(0.08, (0.025, -0.1, 0.40), (0.025, 0.1, 0.40)))
    link_2 = box((-0.05, 0.1, -0.05), (0.05, 0.16, 0.505)) + cylinder(0.07, (0, 0.1, 0), (0, 0.17, 0))
    write_dae(os.path.join(meshes, "link_2.dae"), scaled(link_2, 1000.0), 0.001, "Z_UP", (0.95, 0.45, 0.05))
    write_stl_binary(os.path.join(meshes, "link_3.stl"),
                     cylinder(0.065, (0, -0.09, 0), (0, 0.09, 0)) + box((-0.06, -0.06, -0.04), (0.12, 0.06, 0.08)))
    write_obj(os.path.join(meshes, "link_4.obj"), cylinder(0.045, (0, 0, 0), (0.40, 0, 0)))
    write_stl_binary(os.path.join(meshes, "link_5.stl"), cylinder(0.04, (0, -0.05, 0), (0, 0.05, 0)) +
                     cylinder(0.035, (0, 0, 0), (0.07, 0, 0)))
    write_obj(os.path.join(meshes, "link_6.obj"), cylinder(0.03, (0, 0, 0), (0.012, 0, 0)))

    def link(name, mesh, mass, com, radius, length, along, material):
        return (f'  <link name="{name}">\n'
                f'    <visual><geometry><mesh filename="package://arkin_kr6/meshes/{mesh}"/></geometry>'
                f'<material name="{material}"/></visual>\n' + inertial(mass, com, radius, length, along) + "  </link>\n")

    def joint(name, parent, child, xyz, axis, lower, upper, effort, velocity, damping):
        return (f'  <joint name="{name}" type="revolute">\n    <parent link="{parent}"/><child link="{child}"/>\n'
                f'    <origin xyz="{xyz}" rpy="0 0 0"/><axis xyz="{axis}"/>\n'
                f'    <limit lower="{lower}" upper="{upper}" effort="{effort}" velocity="{velocity}"/>\n'
                f'    <dynamics damping="{damping}"/>\n  </joint>\n')

    urdf = '<?xml version="1.0"?>\n<!-- Written by models/urdf/make_models.py: a KR 6 R900-class arm. -->\n'
    urdf += '<robot name="kr6">\n'
    urdf += '  <material name="kuka_orange"><color rgba="0.95 0.45 0.05 1"/></material>\n'
    urdf += '  <material name="kuka_black"><color rgba="0.12 0.12 0.12 1"/></material>\n'
    urdf += '  <link name="base_link">\n    <visual><geometry><mesh filename="meshes/base.obj"/></geometry>'
    urdf += '<material name="kuka_black"/></visual>\n  </link>\n'
    urdf += link("link_1", "link_1.stl", 12.0, (0, 0, 0.2), 0.1, 0.4, "z", "kuka_orange")
    urdf += link("link_2", "link_2.dae", 9.0, (0, 0.13, 0.22), 0.06, 0.455, "z", "kuka_orange")
    urdf += link("link_3", "link_3.stl", 6.0, (0.03, 0, 0.02), 0.07, 0.18, "y", "kuka_orange")
    urdf += link("link_4", "link_4.obj", 3.0, (0.2, 0, 0), 0.045, 0.4, "x", "kuka_orange")
    urdf += link("link_5", "link_5.stl", 1.5, (0.02, 0, 0), 0.04, 0.1, "y", "kuka_orange")
    urdf += link("link_6", "link_6.obj", 0.3, (0.006, 0, 0), 0.03, 0.012, "x", "kuka_black")
    urdf += '  <link name="tool0"/>\n'
    urdf += joint("joint_a1", "base_link", "link_1", "0 0 0.0", "0 0 1", -2.967, 2.967, 200, 6.28, 0.5)
    urdf += joint("joint_a2", "link_1", "link_2", "0.025 0 0.400", "0 1 0", -1.745, 2.356, 200, 5.23, 0.5)
    urdf += joint("joint_a3", "link_2", "link_3", "0 0 0.455", "0 1 0", -2.094, 2.723, 120, 6.28, 0.3)
    urdf += joint("joint_a4", "link_3", "link_4", "0.0 0 0.035", "1 0 0", -3.229, 3.229, 40, 6.63, 0.02)
    urdf += joint("joint_a5", "link_4", "link_5", "0.420 0 0", "0 1 0", -2.094, 2.094, 40, 5.93, 0.02)
    urdf += joint("joint_a6", "link_5", "link_6", "0.080 0 0", "1 0 0", -6.109, 6.109, 20, 12.57, 0.002)
    urdf += ('  <joint name="flange" type="fixed"><parent link="link_6"/><child link="tool0"/>'
             '<origin xyz="0.012 0 0" rpy="0 0 0"/></joint>\n')
    urdf += "</robot>\n"
    with open(os.path.join(folder, "kr6.urdf"), "w") as f:
        f.write(urdf)


if __name__ == "__main__":
    if len(sys.argv) == 3 and sys.argv[1] == "--out":
        HERE = sys.argv[2]
    elif len(sys.argv) != 1:
        sys.exit("usage: make_models.py [--out DIR]")
    make_ur5()
    make_kr6()
