# CMake toolchain for the Arduino Uno (ATmega328P, 16 MHz) with Debian's gcc-avr 5.4 / binutils-avr / avr-libc.
# Used by the top-level ExternalProject `firmware` (firmware/CMakeLists.txt). Compiler flags that are not
# about the target (optimisation, LTO, language options) live in firmware/CMakeLists.txt.
set(CMAKE_SYSTEM_NAME Generic)
set(CMAKE_SYSTEM_PROCESSOR avr)

set(AVR_MCU atmega328p CACHE STRING "avr-gcc -mmcu value")
set(AVR_F_CPU 16000000L CACHE STRING "CPU clock (Hz) for F_CPU")

find_program(AVR_GCC avr-gcc REQUIRED)
find_program(AVR_GXX avr-g++ REQUIRED)
find_program(AVR_GCC_AR avr-gcc-ar REQUIRED)          # LTO-aware archiver (plain avr-ar drops the IR symbols)
find_program(AVR_GCC_RANLIB avr-gcc-ranlib REQUIRED)
find_program(AVR_OBJCOPY avr-objcopy REQUIRED)
find_program(AVR_SIZE avr-size REQUIRED)
find_program(AVR_NM avr-nm)

set(CMAKE_C_COMPILER ${AVR_GCC})
set(CMAKE_CXX_COMPILER ${AVR_GXX})
set(CMAKE_ASM_COMPILER ${AVR_GCC})
set(CMAKE_AR ${AVR_GCC_AR} CACHE FILEPATH "archiver" FORCE)
set(CMAKE_RANLIB ${AVR_GCC_RANLIB} CACHE FILEPATH "ranlib" FORCE)
set(CMAKE_C_COMPILER_AR ${AVR_GCC_AR})
set(CMAKE_CXX_COMPILER_AR ${AVR_GCC_AR})
set(CMAKE_C_COMPILER_RANLIB ${AVR_GCC_RANLIB})
set(CMAKE_CXX_COMPILER_RANLIB ${AVR_GCC_RANLIB})

# -mmcu / F_CPU are added by firmware/CMakeLists.txt (add_compile_options), not through CMAKE_<LANG>_FLAGS,
# so that a user's -DCMAKE_CXX_FLAGS=... cannot drop them.
# MinSizeRel (CMake's "-Os -DNDEBUG") is the firmware's build type.

# Compiler checks cannot run target programs; a static library is enough to test the compiler.
set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)
set(CMAKE_EXECUTABLE_SUFFIX ".elf")
set(CMAKE_EXECUTABLE_SUFFIX_C ".elf")
set(CMAKE_EXECUTABLE_SUFFIX_CXX ".elf")

# Never pick up host headers or libraries.
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
