# Runs `arkin workspace` on the seed arm (cmake -P, from tests/firmware_like/interference.cmake) and checks
# the printed reach against the model's geometry: shoulder 0.15 m above the base, upper arm 0.25 m +
# forearm 0.22 m + tool 0.06 m = 0.53 m from the shoulder. So the radial reach (distance from the base z
# axis) is at most 0.53 m, the tool height within [0.15 - 0.53, 0.15 + 0.53], and 2000 Halton samples come
# within a few centimetres of the upper bounds (the joint limits keep the tool above -0.38 m). The PNG must exist and be non-trivial.
file(REMOVE ${OUT})
execute_process(COMMAND ${ARKIN} workspace --model ${MODEL} --samples 2000 --out ${OUT}
                OUTPUT_VARIABLE out ERROR_VARIABLE err RESULT_VARIABLE rc)
message(STATUS "${out}${err}")
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "arkin workspace exited with ${rc}")
endif()

function(read_range name)
  if(NOT out MATCHES "${name} min (-?[0-9.]+) max (-?[0-9.]+)")
    message(FATAL_ERROR "no '${name} min .. max ..' line in the output")
  endif()
  set(${name}_min ${CMAKE_MATCH_1} PARENT_SCOPE)
  set(${name}_max ${CMAKE_MATCH_2} PARENT_SCOPE)
endfunction()

# cmake compares numbers as doubles with LESS / GREATER.
function(expect_between value low high what)
  if(value LESS low OR value GREATER high)
    message(FATAL_ERROR "${what} = ${value}, expected within [${low}, ${high}]")
  endif()
endfunction()

read_range(radial_m)
read_range(z_m)
read_range(distance_m)
expect_between(${radial_m_max} 0.47 0.5300 "radial reach max (m)")
expect_between(${radial_m_min} 0.0 0.05 "radial reach min (m)")
expect_between(${z_m_max} 0.62 0.6800 "tool height max (m)")
expect_between(${z_m_min} -0.3800 -0.15 "tool height min (m)")
expect_between(${distance_m_max} 0.50 0.6800 "distance from the base origin max (m)")
if(NOT out MATCHES "volume_m3 ([0-9.]+) \\(([0-9]+) voxels of 0.050 m\\)")
  message(FATAL_ERROR "no volume line")
endif()
# Occupied 0.05 m voxels: each lies within a voxel diagonal (0.087 m) of the 0.53 m sphere about the
# shoulder, so their volume is below 4/3 pi 0.617^3 = 0.98 m^3; 2000 points fill a good part of them.
expect_between(${CMAKE_MATCH_1} 0.05 0.98 "volume estimate (m^3)")

# The default camera (render/camera_look_at.hpp) frames the whole envelope.
if(NOT out MATCHES "wrote [^\n]*: 640x480, 2000 of 2000 envelope points in view")
  message(FATAL_ERROR "the default view does not show every envelope point")
endif()
if(NOT EXISTS ${OUT})
  message(FATAL_ERROR "no PNG written at ${OUT}")
endif()
file(SIZE ${OUT} png_bytes)
if(png_bytes LESS 10000)
  message(FATAL_ERROR "${OUT} is only ${png_bytes} bytes")
endif()
file(READ ${OUT} png_magic LIMIT 4 HEX)
if(NOT png_magic STREQUAL "89504e47")
  message(FATAL_ERROR "${OUT} is not a PNG (starts ${png_magic})")
endif()
