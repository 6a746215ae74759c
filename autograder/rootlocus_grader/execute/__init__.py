"""Running a prepared notebook in a kernel, cell by cell, and reading back the JSON its grader cells emitted."""
