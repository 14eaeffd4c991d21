# The tests of hmpc design (docs/design.md), Python unittest modules run
# with the project's .venv against this build's CLI (HMPC_CLI):
#   design_unit     catalogue checks, genotype, capsule checks against hmpc's
#                   kinematics, the objective's order, the local engine's retries;
#   design_cli      hmpc design end to end: outputs, exit 2 on bad input,
#                   130 / 143 on SIGINT / SIGTERM with no output left;
#   design_engines  the same ranking from the local pool and from Ray (a
#                   local single-node cluster), and a worker SIGKILLed
#                   mid-search (local and Ray) losing no candidate.
# Tiny budgets on a 2 s task copy; the two search tests take a core each
# for their workers, so they do not run beside each other (RESOURCE_LOCK).
foreach(t unit cli engines)
  add_test(NAME design_${t}
           COMMAND ${PROJECT_SOURCE_DIR}/.venv/bin/python -m unittest -v test_design_${t}
           WORKING_DIRECTORY ${CMAKE_CURRENT_LIST_DIR})
  set_tests_properties(design_${t} PROPERTIES TIMEOUT 600
    ENVIRONMENT "MPLBACKEND=Agg;HMPC_CLI=$<TARGET_FILE:hmpc_cli>;PYTHONDONTWRITEBYTECODE=1")
endforeach()
set_tests_properties(design_cli design_engines PROPERTIES RESOURCE_LOCK hmpc_design_cores)
