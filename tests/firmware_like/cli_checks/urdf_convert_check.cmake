# `arkin model convert URDF --out OUT` (cmake -P, from tests/firmware_like/urdf.cmake), then `arkin fk` on
# both files at the same q: the printed tool poses (9 decimals) and every body's must be identical.
file(REMOVE ${OUT})
execute_process(COMMAND ${ARKIN} model convert ${URDF} --package-path ${PACKAGES} --out ${OUT}
                OUTPUT_VARIABLE out ERROR_VARIABLE err RESULT_VARIABLE rc)
message(STATUS "${out}${err}")
if(NOT rc EQUAL 0 OR NOT EXISTS ${OUT})
  message(FATAL_ERROR "arkin model convert exited with ${rc}")
endif()
set(q 0.3 -1.1 1.4 -0.7 1.2 0.4)
execute_process(COMMAND ${ARKIN} fk --model ${URDF} --package-path ${PACKAGES} --links ${q}
                OUTPUT_VARIABLE from_urdf ERROR_VARIABLE err RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "fk on the URDF: ${err}")
endif()
execute_process(COMMAND ${ARKIN} fk --model ${OUT} --links ${q} OUTPUT_VARIABLE from_toml ERROR_VARIABLE err
                RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "fk on the converted TOML: ${err}")
endif()
message(STATUS "${from_urdf}")
if(NOT from_urdf STREQUAL from_toml)
  message(FATAL_ERROR "fk differs:\n${from_urdf}\nvs\n${from_toml}")
endif()
# The converted file names the meshes relative to itself, with their scale and colour.
file(READ ${OUT} text)
if(NOT text MATCHES "forearm_mm\\.stl\", xyz = [^\n]*scale = \\[0\\.001")
  message(FATAL_ERROR "the converted model lost the forearm's millimetre scale:\n${text}")
endif()
