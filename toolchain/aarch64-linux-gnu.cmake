# Cross build for 64-bit ARM boards (Raspberry Pi 4/5, Jetson, i.MX 8) with Debian's cross compiler.
# Tests run through qemu-user, as they would on the board.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(ARKIN_TRIPLE aarch64-linux-gnu)
set(CMAKE_C_COMPILER ${ARKIN_TRIPLE}-gcc)
set(CMAKE_CXX_COMPILER ${ARKIN_TRIPLE}-g++)
set(CMAKE_CROSSCOMPILING_EMULATOR qemu-aarch64-static -L /usr/${ARKIN_TRIPLE})
include(${CMAKE_CURRENT_LIST_DIR}/cross-common.cmake)
