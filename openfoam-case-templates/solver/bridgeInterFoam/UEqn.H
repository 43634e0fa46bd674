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
    Locally averaged momentum equation (derived from interFoam's UEqn.H):

        ddt(eps*rho, U) + div(rhoPhi, U) + eps*divDevRhoReff(U)
      + Ksl*U  (implicit)
     == Ksl*Us
      + fExp - grad(p_rgh) - gh*grad(rho) - (1 - eps)*rho*g + surface tension

    where -grad(p_rgh) - gh*grad(rho) - (1 - eps)*rho*g is -grad(p) + eps*rho*g
    in the p_rgh formulation; the second line is assembled from face values
    (fExp interpolated to the faces) as gravity in interFoam.

\*---------------------------------------------------------------------------*/

    epsBuoy = -(1.0 - epsf)*fvc::interpolate(rho)*(g & mesh.Sf());

    // The explicit force density enters at the faces, like gravity, so that
    // a hydrostatic fExp (e.g. the buoyancy reaction (1 - eps)*grad(p)) is
    // balanced by the pressure gradient without spurious currents
    fExpf = fvc::flux(fExp);

    fvVectorMatrix UEqn
    (
        fvm::ddt(rhoEps, U) + fvm::div(rhoPhi, U)
      + voidfraction*turbulence->divDevRhoReff(rho, U)
      + fvm::Sp(Ksl, U)
     ==
        Ksl*Us
    );

    UEqn.relax();

    if (pimple.momentumPredictor())
    {
        solve
        (
            UEqn
         ==
            fvc::reconstruct
            (
                (
                    mixture.surfaceTensionForce()
                  - ghf*fvc::snGrad(rho)
                  - fvc::snGrad(p_rgh)
                ) * mesh.magSf()
              + epsBuoy
              + fExpf
            )
        );
    }
