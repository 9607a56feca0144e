# Research tools (not part of the product): diagnostics of the local stage's failures.
add_subdirectory(failure_classes)
