from .locus import STYLES, LocusPlot, root_locus_plot
