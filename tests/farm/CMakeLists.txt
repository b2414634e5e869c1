# SPDX-License-Identifier: GPL-3.0-or-later
# The Slurm job graph (blender_addon/farm.py) on a real one-node cluster on 127.0.0.1
# (loopback_slurm.py), its tasks run by Debian's Blender; checked against the single-machine
# animation route. Run by Debian's /usr/bin/python3, which has OpenImageIO and numpy.
get_target_property(sspc_python_dir sspc_python SSPC_PYTHON_BUILD_DIR)
get_target_property(sspc_python_executable sspc_python SSPC_PYTHON_EXECUTABLE)
add_test(NAME farm_slurm_graph
    COMMAND ${sspc_python_executable} ${CMAKE_CURRENT_SOURCE_DIR}/test_slurm_graph.py)
set_tests_properties(farm_slurm_graph PROPERTIES
    LABELS farm
    TIMEOUT 600
    RUN_SERIAL TRUE
    ENVIRONMENT "SSPC_BLENDER=${SSPC_BLENDER_EXECUTABLE};SSPC_TEST_DIR=${CMAKE_CURRENT_BINARY_DIR}/scratch;BLENDER_USER_SCRIPTS=${CMAKE_CURRENT_BINARY_DIR}/scratch/user_scripts;BLENDER_USER_CONFIG=${CMAKE_CURRENT_BINARY_DIR}/scratch/user_config"
    ENVIRONMENT_MODIFICATION "PYTHONPATH=path_list_prepend:${sspc_python_dir}")
