/*---------------------------------------------------------------------------*\
  =========                 |
  \\      /  F ield         | OpenFOAM: The Open Source CFD Toolbox
   \\    /   O peration     |
    \\  /    A nd           | www.openfoam.com
     \\/     M anipulation  |
-------------------------------------------------------------------------------
    Copyright (C) 2011-2017 OpenFOAM Foundation
    Modified for the bridge project (locally averaged CFD-DEM equations,
    FIFO coupling): derived from interFoam of OpenFOAM v1912.
-------------------------------------------------------------------------------
License
    This file is part of OpenFOAM.

    OpenFOAM is free software: you can redistribute it and/or modify it
    under the terms of the GNU General Public License as published by
    the Free Software Foundation, either version 3 of the License, or
    (at your option) any later version.

    OpenFOAM is distributed in the hope that it will be useful, but WITHOUT
    ANY WARRANTY; without even the implied warranty of MERCHANTABILITY or
    FITNESS FOR A PARTICULAR PURPOSE.  See the GNU General Public License
    for more details.

    You should have received a copy of the GNU General Public License
    along with OpenFOAM.  If not, see <http://www.gnu.org/licenses/>.

Description
    Pressure equation with the void fraction (derived from interFoam's
    pEqn.H). U and phi are interstitial, phiEps = epsf*phi is the
    superficial flux, and continuity ddt(eps) + div(phiEps) = 0 gives

        laplacian(epsf*rAUf, p_rgh) == div(epsf*phiHbyA) + ddt(eps)

\*---------------------------------------------------------------------------*/

{
    volScalarField rAU("rAU", 1.0/UEqn.A());
    surfaceScalarField rAUf("rAUf", fvc::interpolate(rAU));
    volVectorField HbyA(constrainHbyA(rAU*UEqn.H(), U, p_rgh));
    surfaceScalarField phiHbyA
    (
        "phiHbyA",
        fvc::flux(HbyA)
      + fvc::interpolate(rhoEps*rAU)*fvc::ddtCorr(U, phi)
    );

    if (p_rgh.needReference())
    {
        adjustPhi(phiHbyA, U, p_rgh);
    }

    surfaceScalarField phig
    (
        (
            mixture.surfaceTensionForce()
          - ghf*fvc::snGrad(rho)
        )*rAUf*mesh.magSf()
      + rAUf*(epsBuoy + fExpf)
    );

    phiHbyA += phig;

    // Update the pressure BCs to ensure flux consistency (interstitial form)
    constrainPressure(p_rgh, U, phiHbyA, rAUf);

    while (pimple.correctNonOrthogonal())
    {
        fvScalarMatrix p_rghEqn
        (
            fvm::laplacian(epsf*rAUf, p_rgh)
         == fvc::div(epsf*phiHbyA) + fvc::ddt(voidfraction)
        );

        p_rghEqn.setReference(pRefCell, getRefCellValue(p_rgh, pRefCell));

        p_rghEqn.solve(mesh.solver(p_rgh.select(pimple.finalInnerIter())));

        if (pimple.finalNonOrthogonalIter())
        {
            phiEps = epsf*phiHbyA - p_rghEqn.flux();
            phi = phiEps/epsf;

            p_rgh.relax();

            U = HbyA
              + rAU*fvc::reconstruct((phig - p_rghEqn.flux()/epsf)/rAUf);
            U.correctBoundaryConditions();
        }
    }

    {
        const volScalarField contErr
        (
            fvc::ddt(voidfraction) + fvc::div(phiEps)
        );
        Info<< "time step continuity errors (eps-weighted): sum local = "
            << runTime.deltaTValue()
              *mag(contErr)().weightedAverage(mesh.V()).value()
            << ", global = "
            << runTime.deltaTValue()*contErr.weightedAverage(mesh.V()).value()
            << endl;
    }

    p == p_rgh + rho*gh;

    if (p_rgh.needReference())
    {
        p += dimensionedScalar
        (
            "p",
            p.dimensions(),
            pRefValue - getRefCellValue(p, pRefCell)
        );
        p_rgh = p - rho*gh;
    }
}
