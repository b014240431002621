# Module libraries: static archives whose objects register their types; executables link
# them with mca_link_modules() so every registration is kept.
add_subdirectory(control)
add_subdirectory(sim)
