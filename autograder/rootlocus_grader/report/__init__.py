"""Result records and their renderings: gradebook, per-submission results, feedback pages, Gradescope, figures."""
