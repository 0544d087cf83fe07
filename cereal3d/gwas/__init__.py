"""GWAS on the measured traits: phenotype assembly, genotype QC, GEMMA, lambda_GC, loci, plots."""
