# The tests of hmpc benchmark and make results-doc (docs/benchmark.md),
# pytest modules run with the project's .venv against this build's CLI
# (HMPC_CLI):
#   benchmark_stats  the bootstrap against known distributions, the
#                    bisection on synthetic monotone predicates, who is
#                    ahead on overlapping and disjoint intervals, the front;
#   benchmark_cli    hmpc benchmark's bad input (exit 2, one line), a tiny
#                    benchmark end to end (one arm and one short task per
#                    split, 2 seeds), SIGTERM leaving no output;
#   results_doc      make results-doc regenerates docs/results.md,
#                    docs/benchmark.md, tuning.md and performance.md from the
#                    committed results/ with no difference; make tune's case
#                    file is the committed benchmark's (test_tune_cases.py);
#                    python/perf_pairs.py against a stand-in hmpc
#                    (test_perf_pairs.py); python/deadline_table.py against
#                    a stand-in hmpc and the deadline block's met / not met
#                    from synthetic figures (test_deadline_table.py).
foreach(t stats report cli)
  add_test(NAME benchmark_${t}
           COMMAND ${PROJECT_SOURCE_DIR}/.venv/bin/python -m pytest -q -p no:cacheprovider
                   test_benchmark_${t}.py
           WORKING_DIRECTORY ${CMAKE_CURRENT_LIST_DIR})
  set_tests_properties(benchmark_${t} PROPERTIES TIMEOUT 600
    ENVIRONMENT "MPLBACKEND=Agg;HMPC_CLI=$<TARGET_FILE:hmpc_cli>;PYTHONDONTWRITEBYTECODE=1")
endforeach()
add_test(NAME results_doc
         COMMAND ${PROJECT_SOURCE_DIR}/.venv/bin/python -m pytest -q -p no:cacheprovider
                 test_results_doc.py test_tune_cases.py test_perf_pairs.py test_deadline_table.py
         WORKING_DIRECTORY ${CMAKE_CURRENT_LIST_DIR})
set_tests_properties(results_doc PROPERTIES TIMEOUT 120
  ENVIRONMENT "MPLBACKEND=Agg;PYTHONDONTWRITEBYTECODE=1")
# The end-to-end run takes both cores for its runs.
set_tests_properties(benchmark_cli PROPERTIES RESOURCE_LOCK hmpc_benchmark_cores)
