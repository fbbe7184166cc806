# Toolchain file for a Cortex-M4F (single-precision FPU, hard-float ABI) with the GNU Arm
# Embedded toolchain and newlib: cmake -DCMAKE_TOOLCHAIN_FILE=cmake/arm-none-eabi.cmake.
# The flags are those of make cross; a firmware with another M4F part keeps them, another
# core (an M7 with a double FPU, an M33) sets its own -mcpu/-mfpu here.
set(CMAKE_SYSTEM_NAME Generic)
set(CMAKE_SYSTEM_PROCESSOR arm)

set(CMAKE_C_COMPILER arm-none-eabi-gcc)
set(CMAKE_CXX_COMPILER arm-none-eabi-g++)
set(CMAKE_ASM_COMPILER arm-none-eabi-gcc)
set(CMAKE_AR arm-none-eabi-ar)
set(CMAKE_RANLIB arm-none-eabi-ranlib)
# No OS to run a test program on: try_compile builds a library, not an executable.
set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)

set(LANDD_M4F_FLAGS "-mcpu=cortex-m4 -mthumb -mfloat-abi=hard -mfpu=fpv4-sp-d16")
set(CMAKE_C_FLAGS_INIT "${LANDD_M4F_FLAGS} -ffunction-sections -fdata-sections -fno-math-errno")
set(CMAKE_CXX_FLAGS_INIT "${LANDD_M4F_FLAGS} -ffunction-sections -fdata-sections -fno-math-errno")
set(CMAKE_EXE_LINKER_FLAGS_INIT "${LANDD_M4F_FLAGS} --specs=nano.specs --specs=nosys.specs -Wl,--gc-sections")
set(CMAKE_C_FLAGS_MINSIZEREL_INIT "-Os -DNDEBUG")

set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)
