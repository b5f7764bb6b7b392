# The validation studies of examples/studies/ at small size (label `validation`: about 2 minutes
# of one core together on an idle machine, see docs/validation.md "Tests").
sphdrop_add_test(test_examples_studies SOURCES studies/test_small_studies.cpp LIBS sphdrop_core
  LABELS validation)
