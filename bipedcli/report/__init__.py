"""report.html: the paper's numbers beside ours, one section per experiment. The only place that writes HTML."""
