# Cross build for 32-bit ARM boards (Raspberry Pi OS armhf, i.MX 6/7) with Debian's cross compiler.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR arm)
set(ARKIN_TRIPLE arm-linux-gnueabihf)
set(CMAKE_C_COMPILER ${ARKIN_TRIPLE}-gcc)
set(CMAKE_CXX_COMPILER ${ARKIN_TRIPLE}-g++)
set(CMAKE_CROSSCOMPILING_EMULATOR qemu-arm-static -L /usr/${ARKIN_TRIPLE})
include(${CMAKE_CURRENT_LIST_DIR}/cross-common.cmake)
