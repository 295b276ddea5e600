"""The accuracy study of the paper: each backlash model compared with the
exact dead zone, the a1 optimisation of the log model (eq. 12), and the
reproduction of the paper's figures and numbers with a report."""
