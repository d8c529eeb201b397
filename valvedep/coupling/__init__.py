"""The coupled time loop: tracking, adhesion adjudication, deposition maps, sticking risk."""
