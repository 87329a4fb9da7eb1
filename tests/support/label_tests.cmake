# Run by ctest after it has read every test below tests/ (see hexflow_label_tests in
# tests/CMakeLists.txt). Gives each test the labels its name asks for: interop and/or slow when
# it matches one of _hexflow_interop_patterns / _hexflow_slow_patterns, else unit, and the
# passive OpenMP wait policy.
# Test names: _hexflow_direct_tests (add_test) and the <target>_TESTS lists that Catch's
# discovery defines.
set(_hexflow_names ${_hexflow_direct_tests})
get_cmake_property(_hexflow_vars VARIABLES)
foreach(_hexflow_v IN LISTS _hexflow_vars)
  if(_hexflow_v MATCHES "_TESTS$")
    list(APPEND _hexflow_names ${${_hexflow_v}})
  endif()
endforeach()
list(REMOVE_DUPLICATES _hexflow_names)
foreach(_hexflow_n IN LISTS _hexflow_names)
  set(_hexflow_labels)
  foreach(_hexflow_kind interop slow)
    foreach(_hexflow_p IN LISTS _hexflow_${_hexflow_kind}_patterns)
      if(_hexflow_n MATCHES "${_hexflow_p}")
        list(APPEND _hexflow_labels ${_hexflow_kind})
        break()
      endif()
    endforeach()
  endforeach()
  if(NOT _hexflow_labels)
    set(_hexflow_labels unit)
  endif()
  # OpenMP's threads sleep while they wait instead of spinning: under ctest -j2 on two cores
  # two spinning test processes slowed each other six-fold (the two Python suites: 3.3 min
  # side by side, 19 s and 60 s alone; 26 s and 66 s side by side with the passive policy).
  set_tests_properties("${_hexflow_n}" PROPERTIES LABELS "${_hexflow_labels}"
                       ENVIRONMENT_MODIFICATION "OMP_WAIT_POLICY=set:PASSIVE")
endforeach()
