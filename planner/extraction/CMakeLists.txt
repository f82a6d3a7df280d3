# Extraction simulation: the cast's distance field, mold pieces, remeshing, heat geodesics and the
# projective-dynamics extraction that scores a piece (seed 2.2.4–2.2.5).
add_library(flexcast_extraction STATIC
    extraction_cast.cpp
    ldlt3_solver.cpp
    mold_piece.cpp
    piece_remesh.cpp
    shell_operators.cpp
    geodesic_heat.cpp
    principal_stretch.cpp
    labelled_remesh.cpp
    extraction_simulation.cpp)
target_link_libraries(flexcast_extraction PUBLIC flexcast_planner Eigen3::Eigen PRIVATE embree TBB::tbb OpenMeshCore)
