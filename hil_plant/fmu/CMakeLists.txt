# hil_plant/fmu/: the FMI 2.0 co-simulation importer (host-only): the FMI C API
# as the project declares it (fmi2_api.h), an FMU unpacked with libzip, its
# modelDescription.xml read with libexpat, the binary loaded with dlopen; and
# hil-fmu (info / run an FMU on its own).
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBZIP REQUIRED IMPORTED_TARGET libzip)
find_package(EXPAT REQUIRED)

add_library(hil_fmu STATIC fmu_archive.cpp model_description.cpp fmu_instance.cpp fmu_run.cpp
            fmu_plant.cpp)
target_link_libraries(hil_fmu PUBLIC hil_error hil_config hil_plant_emulator PRIVATE PkgConfig::LIBZIP EXPAT::EXPAT
                      ${CMAKE_DL_LIBS} hil_warnings)
target_include_directories(hil_fmu PUBLIC ${PROJECT_SOURCE_DIR})

# build/host/bin/hil-fmu
add_executable(hil-fmu hil_fmu_main.cpp)
target_link_libraries(hil-fmu PRIVATE hil_fmu hil_host hil_warnings)
set_target_properties(hil-fmu PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
