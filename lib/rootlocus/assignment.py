"""Optimal assignment of the small root sets a locus has, without scipy.

:func:`optimal_assignment` solves the linear assignment problem (least total cost of a
matching of rows to distinct columns) by shortest augmenting paths with dual prices, the
method of D. F. Crouse, "On implementing 2D rectangular assignment algorithms", IEEE Trans.
Aerospace and Electronic Systems 52(4), 2016. It makes the same choices as
``scipy.optimize.linear_sum_assignment`` (which implements that method) also where several
matchings cost the same: columns are scanned from the last to the first, and among columns
equally close an unassigned one ends the path. It runs in plain Python, which for the few
roots of a locus (up to a dozen) is faster than importing scipy.optimize, and branches are
matched in every kernel and in the grader.

Examples
--------
>>> import numpy as np
>>> optimal_assignment(np.array([[4.0, 1.0, 3.0], [2.0, 0.0, 5.0], [3.0, 2.0, 2.0]])).tolist()
[1, 0, 2]
>>> optimal_assignment(np.ones((3, 3))).tolist()                    # all tied: the identity
[0, 1, 2]
"""

from __future__ import annotations

import math

import numpy as np

from .errors import AssignmentCostError


def optimal_assignment(cost: np.ndarray) -> np.ndarray:
    """Columns assigned to the rows of ``cost`` so that the total cost is least.

    Parameters
    ----------
    cost
        Shape (r, c) with r <= c, finite real numbers: cost[i, j] is the cost of giving
        column j to row i.

    Returns
    -------
    numpy.ndarray
        Shape (r,), intp: entry i is the column of row i, all distinct; the same as
        ``scipy.optimize.linear_sum_assignment(cost)[1]``.

    Raises
    ------
    AssignmentCostError
        If ``cost`` is not 2-D with at most as many rows as columns, or not finite.

    Examples
    --------
    >>> import numpy as np
    >>> optimal_assignment(np.array([[1.0, 2.0, 0.5], [1.0, 9.0, 0.0]])).tolist()
    [0, 2]
    """
    matrix = np.asarray(cost, dtype=float)
    if matrix.ndim != 2 or matrix.shape[0] > matrix.shape[1]:
        raise AssignmentCostError(
            f"the cost matrix has shape {matrix.shape}; give a 2-D array with at most as many "
            "rows as columns (transpose a tall one)")
    if not np.isfinite(matrix).all():
        raise AssignmentCostError(
            "the cost matrix holds NaN or infinite entries; replace a forbidden pairing by a "
            "finite cost larger than any sum of the others")
    rows, columns = matrix.shape
    if rows == 0:
        return np.zeros(0, dtype=np.intp)
    # Python floats: for a dozen rows the scalar loop beats numpy's per-call overhead. The sums
    # are formed in the order linear_sum_assignment forms them, so that they round alike.
    table = matrix.tolist()
    row_price = [0.0] * rows
    column_price = [0.0] * columns
    row_of_column = [-1] * columns
    column_of_row = [-1] * rows
    predecessor = [-1] * columns
    infinity = math.inf
    for start in range(rows):
        distance = [infinity] * columns
        visited_rows: list[int] = []
        visited_columns: list[int] = []
        unvisited = list(range(columns - 1, -1, -1))
        reached = 0.0
        row = start
        while True:
            visited_rows.append(row)
            costs, price = table[row], row_price[row]
            lowest, pick, position = infinity, -1, 0
            for column in unvisited:
                reduced = reached + costs[column] - price - column_price[column]
                here = distance[column]
                if reduced < here:
                    distance[column] = here = reduced
                    predecessor[column] = row
                if here < lowest or (here == lowest and row_of_column[column] < 0):
                    lowest, pick = here, position
                position += 1
            reached = lowest
            column = unvisited[pick]
            visited_columns.append(column)
            unvisited[pick] = unvisited[-1]
            unvisited.pop()
            if row_of_column[column] < 0:
                break
            row = row_of_column[column]
        # new prices keep every reduced cost nonnegative and the matched ones zero
        row_price[start] += reached
        for other in visited_rows[1:]:
            row_price[other] += reached - distance[column_of_row[other]]
        for seen in visited_columns:
            column_price[seen] -= reached - distance[seen]
        # flip the matching along the path that ends at the free column just reached
        while True:
            row = predecessor[column]
            row_of_column[column] = row
            column_of_row[row], column = column, column_of_row[row]
            if row == start:
                break
    return np.array(column_of_row, dtype=np.intp)


__all__ = ["optimal_assignment"]
